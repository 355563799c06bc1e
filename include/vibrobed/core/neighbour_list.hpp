// Verlet lists with a skin, built by binning into cells: O(N) per build.
// Mobile-mobile pairs (half list, same-grain pairs excluded) and mobile-wall
// pairs. A pair is listed when its distance is below r_i + r_j + skin.
//
// Every list holds original particle indices, grouped by pair class so the
// force loops can run one specialised kernel per class (constant rest length):
// mobile pairs by kind_i + kind_j (0 centre-centre, 1 centre-ring, 2
// ring-ring; the discs of disc scenes are centres), wall pairs by the kind of
// the mobile sub-particle (0 centre, 1 ring). The order of the pairs is a pure
// function of the positions, so force sums are deterministic.
//
// The mobile search bins each kind of sub-particle into its own grid, with
// cells as large as that kind's largest cut-off (7 for centres, 2 for the
// small rings at skin 1), sorted by cell into scratch arrays (the particles
// themselves are never reordered). Pairs of one kind scan a half stencil: the
// own cell after the particle, the next cell along the grid's short axis and
// the three cells of the next line, which are two contiguous runs of the
// sorted order. Centre-ring pairs: each centre scans the window of ring cells
// within its reach. Wall discs are binned once per wall set into a grid whose
// cells list every disc within reach of the whole 3x3 neighbourhood, so a
// wall-list build is one cell lookup per particle and needs no binning of particles.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "vibrobed/core/particles.hpp"

namespace vibrobed {

struct PairList {
  static constexpr int kMaxClasses = 3;
  std::vector<std::int32_t> i, j;
  // Pairs [class_begin[c], class_begin[c + 1]) are of class c.
  std::array<std::size_t, kMaxClasses + 1> class_begin{};
  void Clear() {
    i.clear();
    j.clear();
    class_begin.fill(0);
  }
  std::size_t size() const { return i.size(); }
  std::size_t ClassBegin(int c) const { return class_begin[c]; }
  std::size_t ClassEnd(int c) const { return class_begin[c + 1]; }
};

// The Verlet lists' displacement criterion (src/core/rebuild_criterion.hpp):
// the two largest squared displacements since the builds about the common
// shift (mobile pairs), the largest in the vessel frame (its walls) and in the
// lab frame (the tube's list), and the summed displacement.
struct DisplacementMaxima {
  double mobile2 = 0.0, mobile2_second = 0.0, vessel2 = 0.0, lab2 = 0.0, sum_x = 0.0, sum_z = 0.0;
};

// Which wall discs a build takes: body_active[b] must hold, and the body's
// entry of `body_selected` (e.g. only the vessel's bodies, or only the lab-fixed tube).
class NeighbourList {
 public:
  // wall_z_offset[b] is the current lab-frame offset of body b. Builds the
  // mobile list and the wall list of the selected bodies.
  void Build(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
             const std::vector<bool>& body_selected, double wall_radius, double skin);
  // Rebuilds only the mobile list (counted in builds()).
  void BuildMobile(const ParticleArrays& p, double skin);
  // Rebuilds only the first wall list (counted in wall_builds()).
  void BuildWalls(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                  const std::vector<bool>& body_selected, double wall_radius, double skin);
  // Rebuilds only the second wall list (bodies with their own displacement criterion).
  void BuildSecondWalls(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                        const std::vector<bool>& body_selected, double wall_radius, double skin);
  // Same lists by all-pairs search (test oracle); the second wall list is left empty.
  void BuildBruteForce(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                       const std::vector<bool>& body_selected, double wall_radius, double skin);

  const PairList& mobile() const { return mobile_; }
  const PairList& wall() const { return wall_; }
  const PairList& second_wall() const { return second_wall_; }
  long builds() const { return builds_; }            // mobile list (with or without walls)
  long wall_builds() const { return wall_builds_; }  // first wall list alone
  long second_builds() const { return second_builds_; }

 private:
  // Wall discs of one selection binned in the frame of the first selected
  // body; reused while the discs, the selection, the bodies' relative offsets
  // and the reach are unchanged.
  struct WallGrid {
    std::uint64_t key = 0;
    bool valid = false;
    bool empty = true;
    double frame_offset = 0.0;  // lab z of the grid frame's origin
    double x0 = 0.0, z0 = 0.0, inv_cell = 0.0;
    long nx = 0, nz = 0;
    std::vector<std::int32_t> cell_start;  // per cell, the discs within reach of its 3x3 neighbourhood
    std::vector<std::int32_t> wall;        // disc index into WallDiscs
    std::vector<double> wx, wz;            // disc position in the grid frame, per entry
  };
  void PrepareWallGrid(WallGrid& grid, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                       const std::vector<bool>& body_selected, double reach);
  void SearchWalls(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                   const std::vector<bool>& body_selected, double wall_radius, double skin, WallGrid& grid,
                   PairList& out);

  // The sub-particles of one kind, sorted by the cells of their own grid.
  struct CellSet {
    std::vector<std::int32_t> order;  // slot -> particle index
    std::vector<double> x, z, r;      // per slot
    std::vector<std::int32_t> grain;  // per slot
    std::vector<std::int32_t> cell_start, item_cell, fill;
    double x0 = 0.0, z0 = 0.0, inv_cell = 0.0, max_r = 0.0;
    long n_major = 0, n_minor = 0;
    bool x_major = true;
    bool uniform = true;  // equal radii and one sub-particle per grain: no radius or grain test
    std::size_t size() const { return order.size(); }
  };
  // Bins the set's particles (set.order, in particle order) into the set's
  // grid and sorts them by cell; false for a non-finite state.
  bool SortKind(const ParticleArrays& p, double skin, CellSet& set);
  // Appends the set's own pairs (half stencil) / the pairs of a with b (a's
  // window in b's grid) to the candidate buffers; returns the new count.
  std::size_t PairsWithin(const CellSet& set, double skin, std::size_t count);
  std::size_t PairsAcross(const CellSet& a, const CellSet& b, double skin, std::size_t count);
  void Reserve(std::size_t need);

  PairList mobile_;
  PairList wall_;
  PairList second_wall_;
  long builds_ = 0;
  long wall_builds_ = 0;
  long second_builds_ = 0;

  // Mobile search scratch, reused between builds (no allocation once grown).
  CellSet centres_, rings_;
  std::vector<std::int32_t> cand_i_, cand_j_, wall_i_, wall_j_;
  std::vector<std::uint8_t> wall_class_;
  WallGrid first_grid_, second_grid_;
};

}  // namespace vibrobed
