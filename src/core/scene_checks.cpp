#include "vibrobed/core/scene_checks.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vibrobed/core/step_plan.hpp"

namespace vibrobed {
namespace {
// Close packing of equal discs: at most 6 touching neighbours.
constexpr double kMaxContacts = 6.0;
// Area per settled grain, from the model's (docs/MODEL.md) 200 grains over a clear width of 87
// settling to a surface of about 80.
constexpr double kSettledAreaPerPoeschelGrain = 35.0;
// Vibration dilates the bed (docs/MODEL.md: surface 80 -> up to 100).
constexpr double kVibratedDilation = 1.25;
}  // namespace

double MaxAngularFrequency(const SceneDef& scene) {
  const double k = scene.contact.k;
  const double m = scene.grains.sub_mass;
  const double springs = scene.grains.shape == GrainShape::kPoeschel ? 4.0 : 0.0;
  double omega2 = 2.0 * k * (springs + kMaxContacts) / m;
  if (scene.plate.enabled) omega2 += scene.plate.k / m;
  if (scene.containment.enabled) omega2 += scene.containment.k / m;
  return std::sqrt(omega2 * StiffnessScale(scene));  // every stiffness times s
}

double StabilityBound(Integrator integrator) { return integrator == Integrator::kGear ? 1.1 : 2.0; }

double StableDtLimit(const SceneDef& scene) {
  return StabilityBound(scene.run.integrator) / MaxAngularFrequency(scene);
}

double DrivePeriod(const SceneDef& scene) { return 2.0 * std::numbers::pi / scene.drive.omega; }

double ActualDt(const SceneDef& scene) {
  const double period = DrivePeriod(scene);
  const double steps = std::max(1.0, std::round(period / DtTarget(scene)));
  return period / steps;
}

double ExpectedTopGrainHeight(const SceneDef& scene) {
  const double clear_width = scene.vessel.width - 2.0 * scene.vessel.wall_radius;
  double area_per_grain = kSettledAreaPerPoeschelGrain;
  if (scene.grains.shape == GrainShape::kDisc) {
    const double r = scene.grains.disc_radius;
    area_per_grain = 2.0 * std::sqrt(3.0) * r * r;  // hexagonal packing
  }
  const double settled = scene.grains.count * area_per_grain / std::max(clear_width, 1.0);
  return settled * kVibratedDilation;
}

}  // namespace vibrobed
