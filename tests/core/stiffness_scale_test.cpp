// contact.stiffness_scale (step_plan.hpp, docs/MODEL.md §2.1): every stiffness
// times s, every dashpot times sqrt(s), the step divided by sqrt(s); the
// restitution of a single contact does not change, and s = 1 is the model itself.
#include <gtest/gtest.h>

#include <cmath>

#include "vibrobed/testing/scene_builders.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/testing/single_contact.hpp"
#include "vibrobed/core/step_plan.hpp"

namespace vibrobed {
namespace {

TEST(StiffnessScale, OneKeepsEveryValueBitForBit) {
  const SceneDef s = scenes::Maeno1995(5.0, 3.0);
  ASSERT_EQ(s.contact.stiffness_scale, 1.0);
  const StepPlan plan = StepPlan::For(s);
  EXPECT_EQ(plan.contact_k, s.contact.k);
  EXPECT_EQ(plan.contact_gamma, s.contact.gamma);
  EXPECT_EQ(plan.plate_k, s.plate.k);
  EXPECT_EQ(plan.containment_k, s.containment.k);
  EXPECT_EQ(DtTarget(s), s.run.dt);
  const double period = DrivePeriod(s);
  EXPECT_EQ(plan.dt, period / std::round(period / s.run.dt));
}

TEST(StiffnessScale, ScalesStiffnessDampingAndStep) {
  const SceneDef base = scenes::Maeno1995(5.0, 3.0);
  const StepPlan one = StepPlan::For(base);
  for (double scale : {4.0, 16.0, 64.0, 0.25}) {
    SceneDef s = base;
    s.contact.stiffness_scale = scale;
    const StepPlan plan = StepPlan::For(s);
    const double root = std::sqrt(scale);
    EXPECT_DOUBLE_EQ(plan.contact_k, base.contact.k * scale);
    EXPECT_DOUBLE_EQ(plan.contact_gamma, base.contact.gamma * root);
    EXPECT_DOUBLE_EQ(plan.plate_k, base.plate.k * scale);
    EXPECT_DOUBLE_EQ(plan.containment_k, base.containment.k * scale);
    // The damping ratio gamma / (2 sqrt(k m)) is unchanged.
    EXPECT_DOUBLE_EQ(plan.contact_gamma / std::sqrt(plan.contact_k), base.contact.gamma / std::sqrt(base.contact.k));
    // Steps per period follow round(T sqrt(s) / dt): the step shrinks by 1/sqrt(s), up to T's rounding.
    EXPECT_EQ(plan.steps_per_period, std::lround(one.period * root / base.run.dt));
    EXPECT_NEAR(plan.dt * root / one.dt, 1.0, 1e-3);
    // omega_max grows by sqrt(s): omega_max dt, the stability margin, stays.
    EXPECT_NEAR(MaxAngularFrequency(s) / MaxAngularFrequency(base), root, 1e-12 * root);
    EXPECT_NEAR(ActualDt(s) / StableDtLimit(s), one.dt / StableDtLimit(base), 1e-3 * one.dt / StableDtLimit(base));
  }
}

// Restitution of one contact at s = 1, 4, 16, 64 with the same run.dt: the
// analytic e (docs/MODEL.md §2) is independent of s, the contact time is
// t_c(1) / sqrt(s); the measured values agree to a fraction of the step's own error at s = 1.
TEST(StiffnessScale, RestitutionOfASingleContactStays) {
  using experiments::ContactTarget;
  for (ContactTarget target : {ContactTarget::kWallDisc, ContactTarget::kFreeDisc, ContactTarget::kPlate}) {
    const experiments::ContactExpectation ref = experiments::AnalyticContact(target);
    const experiments::Bounce one = experiments::Collide(target, Integrator::kVerlet, 1e-3, 5.25, 1.0);
    const double e_error = std::abs(one.e - ref.e);
    ASSERT_LT(e_error, 2e-3) << experiments::ContactTargetName(target);
    for (double scale : {4.0, 16.0, 64.0}) {
      const experiments::Bounce b = experiments::Collide(target, Integrator::kVerlet, 1e-3, 5.25, scale);
      EXPECT_NEAR(b.e, ref.e, 2e-3) << experiments::ContactTargetName(target) << " s = " << scale;
      // The same discretisation error at every s: e agrees with s = 1 to a quarter of that error
      // (measured: up to 16 %, from T / round(T / dt) rounding the step differently).
      EXPECT_NEAR(b.e, one.e, 0.25 * e_error + 1e-9) << experiments::ContactTargetName(target) << " s = " << scale;
      EXPECT_NEAR(b.time * std::sqrt(scale) / ref.time, 1.0, 5e-3) << experiments::ContactTargetName(target);
      EXPECT_NEAR(b.dt * std::sqrt(scale) / one.dt, 1.0, 1e-3);
    }
  }
}

}  // namespace
}  // namespace vibrobed
