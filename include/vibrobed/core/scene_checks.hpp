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

// Largest omega dt for which the integrator is stable on an undamped harmonic
// oscillator: velocity Verlet 2; the 5-value Gear predictor-corrector
// (19/120, 3/4, 1, 1/2, 1/12) 1.11 (the spectral radius of its amplification
// matrix jumps above 1 there; docs/ACCURACY.md), rounded down to 1.1.
double StabilityBound(Integrator integrator);

// The scene's integrator is stable for omega_max * dt < StabilityBound:
// 2 / omega_max for Verlet, 1.1 / omega_max for Gear.
double StableDtLimit(const SceneDef& scene);

// The dt actually used: T / round(T / dt_target) so strobe times fall on steps.
double ActualDt(const SceneDef& scene);

// Period of the drive (also used as the time unit when the vessel is at rest).
double DrivePeriod(const SceneDef& scene);

// Expected height of the highest grain centre of the vibrated bed, from the
// packing of the settled bed (docs/MODEL.md: 200 grains in Dv = 90 settle to 74-80).
double ExpectedTopGrainHeight(const SceneDef& scene);

}  // namespace vibrobed
