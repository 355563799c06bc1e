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

class NeighbourList {
 public:
  // wall_z_offset[b] is the current lab-frame offset of body b.
  void Build(const ParticleArrays& p, const WallDiscs& walls, const std::vector<double>& wall_z_offset,
             const std::vector<bool>& body_active, double wall_radius, double skin);
  // Same lists by all-pairs search (test oracle).
  void BuildBruteForce(const ParticleArrays& p, const WallDiscs& walls,
                       const std::vector<double>& wall_z_offset, const std::vector<bool>& body_active,
                       double wall_radius, double skin);

  const PairList& mobile() const { return mobile_; }
  const PairList& wall() const { return wall_; }
  long builds() const { return builds_; }

 private:
  PairList mobile_;
  PairList wall_;
  long builds_ = 0;
  // Cell binning scratch, reused between builds.
  std::vector<std::int32_t> cell_start_, cell_items_, item_cell_;
};

}  // namespace vibrobed
