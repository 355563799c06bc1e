#include "vibrobed/testing/single_contact.hpp"

#include <cmath>
#include <numbers>

#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed::experiments {

const char* ContactTargetName(ContactTarget target) {
  switch (target) {
    case ContactTarget::kWallDisc:
      return "wall_disc";
    case ContactTarget::kFreeDisc:
      return "free_discs";
    case ContactTarget::kPlate:
      return "plate";
  }
  return "?";
}

ContactExpectation AnalyticContact(ContactTarget target) {
  switch (target) {
    case ContactTarget::kWallDisc:  // mu = 1: omega_d = sqrt(599)
      return {std::exp(-std::numbers::pi / std::sqrt(599.0)), std::numbers::pi / std::sqrt(599.0)};
    case ContactTarget::kFreeDisc:  // mu = 1/2: omega_d = sqrt(1200 - 4)
      return {std::exp(-2.0 * std::numbers::pi / std::sqrt(1196.0)), std::numbers::pi / std::sqrt(1196.0)};
    case ContactTarget::kPlate:  // undamped k' = 1200
      return {1.0, std::numbers::pi / std::sqrt(1200.0)};
  }
  return {};
}

Bounce Collide(ContactTarget target, Integrator integrator, double dt_target, double lead, double stiffness_scale) {
  SceneDef s = scenes::Bare(target == ContactTarget::kFreeDisc ? 2 : 1, GrainShape::kDisc);
  s.grains.disc_radius = 3.0;
  s.run.dt = dt_target;
  s.run.integrator = integrator;
  s.contact.stiffness_scale = stiffness_scale;
  if (target == ContactTarget::kWallDisc) s.vessel.walls = WallKind::kDiscs;
  if (target == ContactTarget::kPlate) s.plate.enabled = true;
  World world(s);
  const double dt = world.dt();
  const double gap0 = lead * dt;  // approach speed 1
  switch (target) {
    case ContactTarget::kWallDisc:  // above the bottom-row vessel disc at x = 45; c-v rest length 4.5
      world.PlaceGrain(0, 45.0, 4.5 + gap0, 0.0, 0.0, -1.0);
      break;
    case ContactTarget::kFreeDisc:
      world.PlaceGrain(0, 0.0, 0.0, 0.0, 0.5, 0.0);
      world.PlaceGrain(1, 6.0 + gap0, 0.0, 0.0, -0.5, 0.0);
      break;
    case ContactTarget::kPlate:  // the plate acts on the centre, below the bottom line z = 0
      world.PlaceGrain(0, 10.0, gap0, 0.0, 0.0, -1.0);
      break;
  }
  world.Refresh();
  const ParticleArrays& p = world.particles();
  auto gap = [&]() {
    switch (target) {
      case ContactTarget::kWallDisc:
        return std::hypot(p.x[0] - 45.0, p.z[0]) - 4.5;
      case ContactTarget::kFreeDisc:
        return std::hypot(p.x[1] - p.x[0], p.z[1] - p.z[0]) - 6.0;
      case ContactTarget::kPlate:
        return p.z[0];
    }
    return 0.0;
  };
  auto approach = [&]() { return target == ContactTarget::kFreeDisc ? p.vx[0] - p.vx[1] : -p.vz[0]; };
  double t_in = std::nan(""), t_out = std::nan("");
  double prev = gap();
  Bounce b;
  b.dt = dt;
  for (long n = 0; n < 100000 && std::isnan(t_out); ++n) {
    const double t0 = world.time();
    world.Step();
    ++b.steps;
    const double now = gap();
    // Linear interpolation of the zero crossing between the two steps.
    if (std::isnan(t_in) && prev >= 0.0 && now < 0.0) t_in = t0 + dt * prev / (prev - now);
    if (!std::isnan(t_in) && prev < 0.0 && now >= 0.0) t_out = t0 + dt * prev / (prev - now);
    prev = now;
  }
  world.Steps(5);  // free flight again: the velocity is constant
  b.e = -approach();
  b.time = t_out - t_in;
  return b;
}

}  // namespace vibrobed::experiments
