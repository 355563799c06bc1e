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
  // contact.stiffness_scale resolved (docs/MODEL.md §2.1): what the World's force laws use.
  double contact_k = 0.0;       // contact.k x s (pairs and internal springs)
  double contact_gamma = 0.0;   // contact.gamma x sqrt(s): restitution unchanged
  double plate_k = 0.0;         // plate.k x s
  double containment_k = 0.0;   // containment.k x s
  // The preparation (docs/MODEL.md §6): the settling stages step settle_dt =
  // init.settle_dt_factor x dt, the pre-shake steps dt.
  double settle_dt = 0.0;
  long drag_steps = 0;          // init.drag_time / settle_dt
  long free_steps = 0;          // init.free_settle_time / settle_dt
  long preshake_steps = 0;      // init.preshake_periods x 2 pi / init.preshake_omega / dt
  long PreparationSteps() const { return drag_steps + free_steps + preshake_steps; }

  static StepPlan For(const SceneDef& scene);
};

// contact.stiffness_scale s. A linear spring-dashpot of reduced mass mu has the
// damping ratio zeta = gamma / (2 sqrt(k mu)) and restitution e = exp(-pi zeta /
// sqrt(1 - zeta^2)): k -> s k with gamma -> sqrt(s) gamma keeps zeta, hence e,
// and shortens the contact time by 1 / sqrt(s); omega_max grows by sqrt(s), so the
// target step shrinks by 1 / sqrt(s) to keep omega_max dt (stability and the
// accuracy of docs/ACCURACY.md §1) where run.dt put it. s = 1 multiplies by
// exactly 1: every bit of the unscaled model is kept.
double StiffnessScale(const SceneDef& scene);
double DampingScale(const SceneDef& scene);   // sqrt(s)
double DtTarget(const SceneDef& scene);       // run.dt / sqrt(s), before T / round(T / dt)

// Vibration amplitude for the dimensionless acceleration gamma = a omega^2 / g.
double AmplitudeFor(double gamma, double g, double omega);

}  // namespace vibrobed
