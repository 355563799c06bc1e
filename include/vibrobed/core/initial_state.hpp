// The initial-state protocol of docs/MODEL.md section 6: lattice fill with extended
// side walls, settle with drag, settle free, optional pre-shake, then remove
// the extension and put the clock at t = 0 with the case's drive.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>

#include "vibrobed/core/vessel_motion.hpp"

namespace vibrobed {

class World;

class InitialStateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Places all grains on the fill lattice with random orientations and small
// random velocities; throws InitialStateError when they do not fit.
void PlaceGrainsOnLattice(World& world, std::uint64_t seed);

// Runs the whole protocol; afterwards time() == 0 and the case's drive is set.
// `progress`, if set, gets the fraction of the settling done. `stop`, if set,
// is polled every few thousand steps; when it returns true the protocol ends
// early and PrepareInitialState returns false.
bool PrepareInitialState(World& world, std::uint64_t seed, const std::function<void(double)>& progress = {},
                         const std::function<bool()>& stop = {});

// The case's vessel motion, starting at t = 0 (at rest without the "vibration" effect).
VesselMotion CaseDrive(const World& world);

}  // namespace vibrobed
