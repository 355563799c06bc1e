// Monitors of the state sampled at the strobes (case runner, tests): counts
// of configurations the force loops cannot see. Pure functions of the state.
#pragma once

#include "vibrobed/core/neighbour_list.hpp"
#include "vibrobed/core/particles.hpp"

namespace vibrobed {

// Ring discs whose centre lies inside a foreign centre disc of radius rc
// (listed mobile pairs of different kinds).
int CountTunnelling(const ParticleArrays& p, const PairList& mobile, double rc);
// Sub-particles whose centre is below the bottom line z = bottom.
int CountBelowBottom(const ParticleArrays& p, double bottom);
// Five-disc grains with a ring diagonal (1-3 or 2-4) shorter than arm = Rc + Rr.
int CountFoldedGrains(const ParticleArrays& p, double arm);
// Grains whose centre is outside [0, width] or below the bottom line.
int CountGrainsOutside(const ParticleArrays& p, int per_grain, double width, double bottom);

}  // namespace vibrobed
