// StepPlan: the derived values the World and the case code share.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

TEST(StepPlan, PaperCaseValues) {
  SceneDef s = scenes::Maeno1995(6.0, 3.0);
  s.run.dt = 1e-3;
  const StepPlan plan = StepPlan::For(s);
  const double period = 2 * std::numbers::pi / 3.0;
  EXPECT_DOUBLE_EQ(plan.period, period);
  EXPECT_EQ(plan.steps_per_period, std::lround(period / 1e-3));  // 2094
  EXPECT_DOUBLE_EQ(plan.dt * static_cast<double>(plan.steps_per_period), period);
  EXPECT_EQ(plan.per_grain, 5);
  EXPECT_EQ(plan.sub_particles, 5L * s.grains.count);
  EXPECT_DOUBLE_EQ(plan.drive_amplitude, 6.0 * s.gravity.g / 9.0);
  const World world(s);
  EXPECT_EQ(world.dt(), plan.dt);
  EXPECT_EQ(world.per_grain(), plan.per_grain);
}

TEST(StepPlan, DiscsHaveOneSubParticlePerGrain) {
  const StepPlan plan = StepPlan::For(scenes::Discs(100));
  EXPECT_EQ(plan.per_grain, 1);
  EXPECT_EQ(plan.sub_particles, 100);
}

}  // namespace
}  // namespace vibrobed
