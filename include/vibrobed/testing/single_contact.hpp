// One binary collision, as a scene and its measurement (docs/MODEL.md §2 and 8): a disc
// against an immovable vessel disc, two free discs head on, or a disc on the
// one-sided plate. Shared by the contact tests and the accuracy benchmark,
// like the scene builders (the vibrobed::testing library).
#pragma once

#include "vibrobed/core/scene_def.hpp"

namespace vibrobed::experiments {

enum class ContactTarget { kWallDisc, kFreeDisc, kPlate };

// "wall_disc", "free_discs", "plate".
const char* ContactTargetName(ContactTarget target);

// Restitution coefficient e and contact time of the model's (docs/MODEL.md) law:
// e = exp(-pi gamma_eff / (2 omega_d)), time pi / omega_d,
// omega_d = sqrt(k / mu - (gamma / 2 mu)^2), k = 600, gamma = 2, m = 1
// (mu = 1 against the wall disc, 1/2 for two free discs; the plate is undamped, k' = 1200).
struct ContactExpectation {
  double e = 0.0;
  double time = 0.0;
};
ContactExpectation AnalyticContact(ContactTarget target);

struct Bounce {
  double e = 0.0;     // -(approach speed after) / (approach speed before)
  double time = 0.0;  // from first overlap to separation, interpolated within a step; NaN if incomplete
  double dt = 0.0;    // the world's actual step
  long steps = 0;     // steps until separation
};

// One collision at approach speed 1, starting `lead` steps before contact:
// the fractional part of `lead` sets where in a step the contact begins.
// stiffness_scale: contact.stiffness_scale of the scene (the step follows it).
Bounce Collide(ContactTarget target, Integrator integrator, double dt_target, double lead,
               double stiffness_scale = 1.0);

}  // namespace vibrobed::experiments
