// Blow-up detection (World::Step every few steps): non-finite values, torn
// grains, escaped grains. A pure function of the state.
#pragma once

#include <optional>

#include "vibrobed/core/particles.hpp"
#include "vibrobed/core/world.hpp"

namespace vibrobed {

struct HealthLimits {
  int per_grain = 1;
  double torn_strain = 0.0;  // |d - l| / l of an internal spring that tears the grain
  double width = 0.0;        // vessel width
  double margin = 0.0;       // how far below the bottom line a grain centre may go
  double top = 0.0;          // how far above it
};

// The first failure found, reported at `step`; `vessel_z` is the vessel's lab offset.
std::optional<Failure> CheckHealth(const ParticleArrays& p, const Bonds& bonds, const HealthLimits& limits,
                                   double vessel_z, long step);

}  // namespace vibrobed
