// Verlet lists with a skin, built by binning into cells: O(N) per build.
// Mobile-mobile pairs (half list, same-grain pairs excluded) and mobile-wall
// pairs. A pair is listed when its distance is below r_i + r_j + skin.
#pragma once

#include <cstdint>
#include <vector>

#include "vibrobed/core/particles.hpp"

namespace vibrobed {

struct PairList {
  std::vector<std::int32_t> i, j;
  void Clear() {
    i.clear();
    j.clear();
  }
  std::size_t size() const { return i.size(); }
};

// Which wall discs a build takes: body_active[b] must hold, and the body's
// entry of `body_selected` (e.g. only the vessel's bodies, or only the lab-fixed tube).
class NeighbourList {
 public:
  // wall_z_offset[b] is the current lab-frame offset of body b. Builds the
  // mobile list and the wall list of the selected bodies.
  void Build(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
             const std::vector<bool>& body_selected, double wall_radius, double skin);
  // Rebuilds only the second wall list (bodies with their own displacement criterion).
  void BuildSecondWalls(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                        const std::vector<bool>& body_selected, double wall_radius, double skin);
  // Same lists by all-pairs search (test oracle).
  void BuildBruteForce(const ParticleArrays& p, const WallDiscs& walls,
                       const std::vector<double>& wall_z_offset, const std::vector<bool>& body_selected,
                       double wall_radius, double skin);

  const PairList& mobile() const { return mobile_; }
  const PairList& wall() const { return wall_; }
  const PairList& second_wall() const { return second_wall_; }
  long builds() const { return builds_; }
  long second_builds() const { return second_builds_; }

 private:
  void BinAndSearch(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
                    const std::vector<bool>& body_selected, double wall_radius, double skin, bool mobile_pairs,
                    PairList& wall_out);
  PairList mobile_;
  PairList wall_;
  PairList second_wall_;
  long builds_ = 0;
  long second_builds_ = 0;
  std::vector<double> item_x_, item_z_;
  std::vector<std::int32_t> wall_index_;
  // Cell binning scratch, reused between builds.
  std::vector<std::int32_t> cell_start_, cell_items_, item_cell_;
};

}  // namespace vibrobed
