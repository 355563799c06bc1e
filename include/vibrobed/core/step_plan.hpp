// Values derived from a scene, resolved once: the World and the case code read
// them here instead of recomputing them (each used to be computed in several
// places, where two spellings could drift apart).
#pragma once

#include "vibrobed/core/scene_def.hpp"

namespace vibrobed {

struct StepPlan {
  double period = 0.0;          // drive period T (the time unit when the vessel is at rest)
  double dt = 0.0;              // actual step: T / round(T / dt_target), so strobes fall on steps
  long steps_per_period = 0;    // round(T / dt)
  int per_grain = 1;            // sub-particles per grain: 5 for the five-disc grain, 1 for a disc
  long sub_particles = 0;       // grains x per_grain
  double drive_amplitude = 0.0;  // Gamma g / omega^2 of the drive
  double preshake_amplitude = 0.0;  // the same for the preparation's pre-shake

  static StepPlan For(const SceneDef& scene);
};

// Vibration amplitude for the dimensionless acceleration gamma = a omega^2 / g.
double AmplitudeFor(double gamma, double g, double omega);

}  // namespace vibrobed
