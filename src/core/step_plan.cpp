#include "vibrobed/core/step_plan.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vibrobed/core/scene_checks.hpp"

namespace vibrobed {

double AmplitudeFor(double gamma, double g, double omega) { return gamma * g / (omega * omega); }

double StiffnessScale(const SceneDef& scene) { return scene.contact.stiffness_scale; }
double DampingScale(const SceneDef& scene) { return std::sqrt(scene.contact.stiffness_scale); }
double DtTarget(const SceneDef& scene) { return scene.run.dt / DampingScale(scene); }

namespace {
long StepsFor(double duration, double dt) { return std::lround(std::max(0.0, duration) / dt); }
}  // namespace

StepPlan StepPlan::For(const SceneDef& scene) {
  StepPlan plan;
  plan.period = DrivePeriod(scene);
  plan.dt = ActualDt(scene);
  plan.steps_per_period = std::lround(plan.period / plan.dt);
  plan.per_grain = scene.grains.shape == GrainShape::kPoeschel ? 5 : 1;
  plan.sub_particles = static_cast<long>(scene.grains.count) * plan.per_grain;
  plan.drive_amplitude = AmplitudeFor(scene.drive.gamma, scene.gravity.g, scene.drive.omega);
  plan.preshake_amplitude = AmplitudeFor(scene.init.preshake_gamma, scene.gravity.g, scene.init.preshake_omega);
  const double s = StiffnessScale(scene);
  plan.contact_k = scene.contact.k * s;
  plan.contact_gamma = scene.contact.gamma * DampingScale(scene);
  plan.plate_k = scene.plate.k * s;
  plan.containment_k = scene.containment.k * s;
  const InitDef& init = scene.init;
  plan.settle_dt = plan.dt * init.settle_dt_factor;
  plan.drag_steps = StepsFor(init.drag_time, plan.settle_dt);
  plan.free_steps = StepsFor(init.free_settle_time, plan.settle_dt);
  plan.preshake_steps =
      init.preshake_periods > 0 ? StepsFor(init.preshake_periods * 2 * std::numbers::pi / init.preshake_omega, plan.dt)
                                : 0;
  return plan;
}

double TubeDiscRadius(const SceneDef& scene) {
  return scene.tube.wall_radius > 0.0 ? scene.tube.wall_radius : scene.vessel.wall_radius;
}

double TubeSpacing(const SceneDef& scene) { return scene.tube.spacing > 0.0 ? scene.tube.spacing : scene.vessel.spacing; }

bool HasFlatTube(const SceneDef& scene) {
  return scene.tube.enabled && scene.tube.columns && scene.tube.walls == WallKind::kFlat;
}

}  // namespace vibrobed
