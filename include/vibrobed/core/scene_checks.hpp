// Physical sanity checks on a SceneDef that need the model, not the text:
// the explicit-integration stability limit and the expected bed height.
// The scene parser calls these so it can name the offending key and line.
#pragma once

#include "vibrobed/core/scene_def.hpp"

namespace vibrobed {

// Conservative estimate of the largest angular frequency in the scene: a
// Gershgorin bound 2 k n / m over the stiffest sub-particle (springs plus
// close-packed contacts), plus the plate and containment stiffnesses.
double MaxAngularFrequency(const SceneDef& scene);

// Velocity Verlet is stable for omega_max * dt < 2.
double StableDtLimit(const SceneDef& scene);

// The dt actually used: T / round(T / dt_target) so strobe times fall on steps.
double ActualDt(const SceneDef& scene);

// Period of the drive (also used as the time unit when the vessel is at rest).
double DrivePeriod(const SceneDef& scene);

// Expected height of the highest grain centre of the vibrated bed, from the
// packing of the settled bed (SPEC: 200 grains in Dv = 90 settle to 74-80).
double ExpectedTopGrainHeight(const SceneDef& scene);

}  // namespace vibrobed
