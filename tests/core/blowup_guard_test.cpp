// Blow-up guards of a running case (docs/MODEL.md §7.3): a case that goes non-finite,
// tears a grain, loses a grain or (when the energy is measured) gains energy
// beyond its budget ends with status kFailed, the reason and the step. Each
// failure mode is forced here by a SceneDef the parser would refuse (a NaN, a
// time step above the stability limit, grains started outside the vessel) or
// by putting a World into the bad state directly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

// World checks its health every kHealthInterval steps (50 in world.cpp); a
// failure is reported at the first check after it, so within this many steps.
constexpr long kHealthInterval = 50;

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void Print(const char* what, const CaseResult& r) {
  std::printf("%s: status %s, fail_step %ld, reason \"%s\"\n", what, StatusName(r.status), r.fail_step,
              r.reason.c_str());
}

// A few paper grains on the fill lattice, vibrated at once: no settling stage,
// so the first step of the case is step 1 after t = 0.
SceneDef Unsettled(int grains = 30) {
  SceneDef s = scenes::Maeno1995NoTube(5.0, 3.0);
  s.grains.count = grains;
  s.init.drag_time = 0.0;
  s.init.free_settle_time = 0.0;
  s.run.periods = 4;
  s.run.transient_periods = 1;
  return s;
}

// Guards against: a NaN in the state going unnoticed (every later force, level
// and flow count would be garbage). gravity.g = NaN poisons every velocity in
// the first step; the parser rejects nan, so only a hand-made SceneDef gets here.
TEST(BlowUpGuard, NonFiniteStateFailsAtTheNextCheck) {
  SceneDef s = Unsettled();
  s.gravity.g = std::numeric_limits<double>::quiet_NaN();
  const CaseResult r = RunCase(s);
  Print("gravity NaN", r);
  ASSERT_EQ(r.status, CaseStatus::kFailed);
  EXPECT_TRUE(Contains(r.reason, "non-finite state (NaN or Inf)")) << r.reason;
  EXPECT_GT(r.fail_step, 0);  // steps after t = 0: the first check after step 1
  EXPECT_LE(r.fail_step, kHealthInterval);
}

// Guards against: a time step far beyond the stability limit (set in a SceneDef,
// bypassing the parser's guard) running on, or crashing the neighbour search,
// instead of failing with a reason. The springs and contacts go unstable in
// the first settling steps; the case must fail there, cleanly, and say so.
TEST(BlowUpGuard, HugeTimeStepFailsDuringSettling) {
  for (const double factor : {2.0, 12.0}) {
    SceneDef s = scenes::Maeno1995(5.0, 3.0, 30.0);
    s.measure.energy = true;
    s.run.dt = factor * StableDtLimit(s);
    const CaseResult r = RunCase(s);
    char what[64];
    std::snprintf(what, sizeof what, "dt %.3g (%.0f x the limit)", s.run.dt, factor);
    Print(what, r);
    ASSERT_EQ(r.status, CaseStatus::kFailed) << what;
    EXPECT_TRUE(Contains(r.reason, "during settling: ")) << r.reason;
    EXPECT_TRUE(Contains(r.reason, "non-finite state") || Contains(r.reason, "torn apart") ||
                Contains(r.reason, "escaped the vessel"))
        << r.reason;
    EXPECT_GT(r.fail_step, 0);
    // Long before the end of the settling (60 time units).
    const long settle = std::lround((s.init.drag_time + s.init.free_settle_time) / ActualDt(s));
    EXPECT_LT(r.fail_step, settle / 2);
    EXPECT_EQ(r.settle_steps, r.fail_step);  // the world stopped at the failure
  }
}

// Guards against: a torn grain (an internal spring strained beyond
// run.torn_strain) going unnoticed. Set directly: one ring disc pulled out to
// twice its rest distance (strain 1.0 > 0.5, the model's (docs/MODEL.md) criterion).
TEST(BlowUpGuard, DeformedGrainIsTorn) {
  SceneDef s = scenes::Bare(1, GrainShape::kPoeschel);
  ASSERT_EQ(s.run.torn_strain, 0.5);
  World world(s);
  world.PlaceGrain(0, 0.0, 0.0, 0.0, 0.0, 0.0);
  world.mutable_particles().x[1] = 2.0 * (s.grains.centre_radius + s.grains.ring_radius);  // ring 1 on the +x axis
  world.Refresh();
  const std::optional<Failure> now = world.CheckHealth();
  ASSERT_TRUE(now.has_value());
  std::printf("deformed grain: \"%s\" at step %ld\n", now->reason.c_str(), now->step);
  EXPECT_TRUE(Contains(now->reason, "grain 0 torn apart (spring 0-1 strain 1.000000 > 0.500000)")) << now->reason;
  // Stepping on, the first periodic check reports it and the world stops.
  world.Steps(10 * kHealthInterval);
  ASSERT_TRUE(world.failure().has_value());
  std::printf("  while stepping: \"%s\" at step %ld\n", world.failure()->reason.c_str(), world.failure()->step);
  EXPECT_TRUE(Contains(world.failure()->reason, "torn apart")) << world.failure()->reason;
  EXPECT_GT(world.failure()->step, 0);
  EXPECT_EQ(world.step_count(), world.failure()->step);  // no step after the failure
}

// A folded grain: ring 1 pushed through its centre onto ring 3 leaves every
// spring at rest length (c-1 = 3.5, 1-2 = 1-4 = 4.95), so the strain guard
// passes it; CountFoldedGrains sees the collapsed 1-3 diagonal. Recorded, not
// a failure (a limit of the soft model at Gamma 7, omega 3; docs/ACCURACY.md).
TEST(BlowUpGuard, FoldedGrainIsCountedButNotTorn) {
  SceneDef s = scenes::Bare(2, GrainShape::kPoeschel);
  World world(s);
  world.PlaceGrain(0, 0.0, 0.0, 0.0, 0.0, 0.0);
  world.PlaceGrain(1, 20.0, 0.0, 0.3, 0.0, 0.0);
  world.Refresh();
  EXPECT_EQ(world.CountFoldedGrains(), 0);
  ParticleArrays& p = world.mutable_particles();
  p.x[1] = p.x[3];  // ring 1 (at +x) onto ring 3 (at -x)
  p.z[1] = p.z[3];
  world.Refresh();
  EXPECT_FALSE(world.CheckHealth().has_value());
  EXPECT_EQ(world.CountFoldedGrains(), 1);
  // Ring 1 near its centre: the 1-3 diagonal about Rc + Rr = 3.5, the threshold.
  p.x[1] = p.x[0] + 0.1;
  p.z[1] = p.z[3];
  EXPECT_EQ(world.CountFoldedGrains(), 0);  // 3.6
  p.x[1] = p.x[0] - 0.1;
  EXPECT_EQ(world.CountFoldedGrains(), 1);  // 3.4
}

// The same through RunCase: a torn_strain below what a resting bed's springs
// reach under its own weight (~1e-2) tears grains while settling.
TEST(BlowUpGuard, TornGrainFailsTheCase) {
  SceneDef s = Unsettled();
  s.init.drag_time = 2.0;  // a short settle: the grains land on each other and the bottom
  s.run.torn_strain = 1e-3;
  const CaseResult r = RunCase(s);
  Print("torn_strain 1e-3", r);
  ASSERT_EQ(r.status, CaseStatus::kFailed);
  EXPECT_TRUE(Contains(r.reason, "during settling: grain ")) << r.reason;
  EXPECT_TRUE(Contains(r.reason, "torn apart")) << r.reason;
  EXPECT_TRUE(Contains(r.reason, "> 0.001000")) << r.reason;
  EXPECT_GT(r.fail_step, 0);
}

// Guards against: a tear that the periodic health check misses because the
// grain recovered its shape between two samples (a hard impact compresses a
// spring for a few tens of steps). The force loop's strain maximum is checked
// at every period end too, so a case that ends "done" never had a strain above
// its torn_strain. A single grain dropped from 100 hits the bottom at 44
// (strain ~0.46); torn_strain is swept up to just below that maximum.
TEST(BlowUpGuard, TransientTearFailsTheCase) {
  SceneDef s = Unsettled(1);
  s.init.lattice_rows = 1;
  s.init.lattice_z0 = 100.0;
  s.init.max_speed = 0.0;
  s.run.periods = 6;
  const CaseResult healthy = RunCase(s);  // torn_strain 0.9
  Print("grain dropped from 100, torn_strain 0.9", healthy);
  ASSERT_EQ(healthy.status, CaseStatus::kDone) << healthy.reason;
  const double peak = healthy.monitors.max_spring_strain;
  std::printf("  max spring strain of the drop %.4f\n", peak);
  ASSERT_GT(peak, 0.3);
  int between = 0;
  for (const double fraction : {0.7, 0.9, 0.97, 0.99, 0.995, 0.999}) {
    s.run.torn_strain = fraction * peak;
    const CaseResult r = RunCase(s);
    char what[80];
    std::snprintf(what, sizeof what, "  torn_strain %.4f", s.run.torn_strain);
    Print(what, r);
    ASSERT_EQ(r.status, CaseStatus::kFailed) << what;
    EXPECT_TRUE(Contains(r.reason, "torn apart")) << r.reason;
    EXPECT_GT(r.fail_step, 0);
    if (Contains(r.reason, "between health checks")) ++between;
  }
  std::printf("  %d of 6 caught only by the strain maximum between health checks\n", between);
  // The sampled strain (0.445 at step 4500) is 3.7% below the peak: the top
  // thresholds are only caught by the strain maximum.
  EXPECT_GE(between, 1);
}

// Guards against: grains that left the vessel staying in the case (they gain
// energy on the unbounded plate and corrupt the flow count, docs/MODEL.md §3). Grains
// started 200 below the bottom row, with no plate to push them back, fall away.
TEST(BlowUpGuard, GrainsOutsideTheVesselFailTheCase) {
  SceneDef s = Unsettled(10);
  s.plate.enabled = false;
  s.init.lattice_rows = 1;
  s.init.lattice_z0 = -200.0;
  const CaseResult r = RunCase(s);
  Print("grains below the vessel", r);
  ASSERT_EQ(r.status, CaseStatus::kFailed);
  EXPECT_TRUE(Contains(r.reason, "grain 0 escaped the vessel")) << r.reason;
  EXPECT_GT(r.fail_step, 0);
  EXPECT_LE(r.fail_step, kHealthInterval);
}

// A disc fired at 200 (about 10x any vessel speed of the grid squared, an
// extreme impact) punches through the side wall's discs; without the side
// backstops it escapes and the world fails, with them it is caught and stays.
TEST(BlowUpGuard, DiscShotThroughTheSideWall) {
  for (const bool containment : {false, true}) {
    SceneDef s = scenes::Bare(1, GrainShape::kDisc);
    s.vessel.walls = WallKind::kDiscs;
    s.containment.enabled = containment;
    World world(s);
    world.PlaceGrain(0, 20.0, 31.5, 0.0, -200.0, 0.0);  // aimed between the wall discs at z = 30 and 33
    world.Refresh();
    double min_x = 20.0;
    for (int n = 0; n < 2000 && !world.failure(); ++n) {
      world.Step();
      min_x = std::min(min_x, world.particles().x[0]);
    }
    std::printf("disc at 200 into the side wall, containment %s: min x %.2f, %s\n", containment ? "on" : "off", min_x,
                world.failure() ? world.failure()->reason.c_str() : "no failure");
    if (containment) {
      EXPECT_FALSE(world.failure().has_value()) << world.failure()->reason;
      EXPECT_GT(min_x, -10.0);
      EXPECT_GT(world.monitors().containment_activations, 0);
    } else {
      ASSERT_TRUE(world.failure().has_value());
      EXPECT_TRUE(Contains(world.failure()->reason, "grain 0 escaped the vessel")) << world.failure()->reason;
      EXPECT_EQ(world.step_count(), world.failure()->step);
    }
  }
}

// Guards against: energy growth that stays finite and inside the vessel for a
// while (an integrator instability) going unnoticed. A disc on the undamped
// plate (k' = 1200, 2 / omega = 0.0577) at dt = 0.06 gains energy at every
// bounce. With the energy measured the case fails at a period end; the check
// runs only when the energy is measured.
TEST(BlowUpGuard, EnergyGrowthFailsWhenTheEnergyIsMeasured) {
  SceneDef s = scenes::Bare(1, GrainShape::kDisc);
  s.plate.enabled = true;
  s.gravity.enabled = true;
  s.init.lattice_rows = 1;
  s.init.lattice_z0 = 5.0;
  s.init.max_speed = 0.0;
  s.init.drag_time = 0.0;
  s.init.free_settle_time = 0.0;
  s.run.periods = 20;
  s.run.transient_periods = 1;
  s.run.dt = 0.06;
  s.measure.energy = true;
  ASSERT_GT(ActualDt(s), 2.0 / std::sqrt(s.plate.k));
  const CaseResult r = RunCase(s);
  Print("disc on the plate, dt 0.06, energy measured", r);
  ASSERT_EQ(r.status, CaseStatus::kFailed);
  EXPECT_TRUE(Contains(r.reason, "energy grew beyond its budget (residual ")) << r.reason;
  const long spp = std::lround(DrivePeriod(s) / ActualDt(s));
  EXPECT_GT(r.fail_step, 0);
  EXPECT_EQ(r.fail_step % spp, 0);  // checked at period ends
  EXPECT_GT(r.monitors.energy_residual, 0.5);

  s.measure.energy = false;
  const CaseResult unmeasured = RunCase(s);
  Print("  the same without the energy measurement", unmeasured);
  std::printf("  final kinetic energy %.3g (measured: %.3g; dropped from 5, it started with m g z = %.0f)\n",
              unmeasured.final_kinetic_energy, r.final_kinetic_energy, 9.8 * 5.0);
  EXPECT_FALSE(Contains(unmeasured.reason, "energy")) << unmeasured.reason;
  // Nothing else catches this one: the disc stays finite and inside, with an absurd energy.
  EXPECT_GT(unmeasured.final_kinetic_energy, 100.0 * 9.8 * 5.0);
}

}  // namespace
}  // namespace vibrobed
