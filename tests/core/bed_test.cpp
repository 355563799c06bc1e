// Whole-bed checks (docs/MODEL.md §8): the settled bed's force balance and surface
// height, lift-off of a single grain from the vibrating bottom, mirror symmetry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/measure/surface_level.hpp"
#include "vibrobed/core/random.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/step_plan.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

// Settles a paper scene once per test suite (60 time units, ~60k steps).
std::unique_ptr<World> Settled(SceneDef s) {
  s.drive.enabled = false;  // the vessel stays at rest after the protocol too
  auto world = std::make_unique<World>(s);
  PrepareInitialState(*world, s.run.seed);
  return world;
}

struct Balance {
  double now = 0.0;   // right after PrepareInitialState
  double mean = 0.0;  // averaged over the next time unit (residual rattling averages out)
  double ke = 0.0;
};

Balance VerticalForce(World& world) {
  Balance b;
  b.now = world.wall_vertical_force();
  const long n = std::lround(1.0 / world.dt());
  double sum = 0.0;
  for (long k = 0; k < n; ++k) {
    world.Step();
    sum += world.wall_vertical_force();
  }
  b.mean = sum / static_cast<double>(n);
  b.ke = world.KineticEnergy();
  return b;
}

constexpr double kWeight = 200 * 5 * 9.8;  // 9800

TEST(BedStatic, ForceBalanceWithTube) {
  const auto world = Settled(scenes::Maeno1995());
  ASSERT_FALSE(world->failure().has_value());
  const SurfaceLevels levels = MeasureSurfaceLevels(*world);
  const Balance b = VerticalForce(*world);
  std::printf(
      "maeno1995 (Dc 30) settled: wall force %.2f now, %.2f mean (weight %.0f), KE %.3g, z_i %.2f z_o %.2f dz %.2f\n",
      b.now, b.mean, kWeight, b.ke, levels.z_inside, levels.z_outside, levels.delta_z);
  // At rest the vessel, tube and plate carry the weight; the residual motion
  // (M a_cm) is well below 1%.
  EXPECT_NEAR(b.now, kWeight, 0.01 * kWeight);
  EXPECT_NEAR(b.mean, kWeight, 0.01 * kWeight);
}

TEST(BedStatic, ForceBalanceAndSurfaceWithoutTube) {
  const auto world = Settled(scenes::Maeno1995NoTube());
  ASSERT_FALSE(world->failure().has_value());
  const SurfaceLevels levels = MeasureSurfaceLevels(*world);
  const Balance b = VerticalForce(*world);
  std::printf("maeno1995_notube settled: wall force %.2f now, %.2f mean (weight %.0f), KE %.3g, surface z_o %.2f\n",
              b.now, b.mean, kWeight, b.ke, levels.z_outside);
  EXPECT_NEAR(b.now, kWeight, 0.01 * kWeight);
  EXPECT_NEAR(b.mean, kWeight, 0.01 * kWeight);
  // docs/MODEL.md §8: surface (no tube, m = 15) ~ 74-80.
  EXPECT_GE(levels.z_outside, 74.0);
  EXPECT_LE(levels.z_outside, 80.0);
}

// init.settle_dt_factor 5 (docs/STATISTICS.md §4.2): the settling stages in a
// fifth of the steps reach the same static bed: the weight is carried, the
// surface is where the fine steps put it, and the clock and the step are the
// run's again at t = 0.
TEST(BedStatic, CoarseSettlingStepsReachTheSameStaticBed) {
  SceneDef fine = scenes::Maeno1995NoTube();
  SceneDef coarse = fine;
  coarse.init.settle_dt_factor = 5.0;
  const auto a = Settled(fine);
  const auto b = Settled(coarse);
  ASSERT_FALSE(a->failure().has_value());
  ASSERT_FALSE(b->failure().has_value());
  const StepPlan& plan = b->plan();
  EXPECT_EQ(plan.settle_dt, 5.0 * plan.dt);
  EXPECT_EQ(b->step_count(), plan.drag_steps + plan.free_steps);
  EXPECT_NEAR(static_cast<double>(b->step_count()), static_cast<double>(a->step_count()) / 5.0, 1.0);
  EXPECT_EQ(b->time(), 0.0);
  EXPECT_EQ(b->dt(), a->dt());
  const double za = MeasureSurfaceLevels(*a).z_outside;
  const double zb = MeasureSurfaceLevels(*b).z_outside;
  const Balance fb = VerticalForce(*b);
  std::printf("settled with factor 1 / 5: surface %.2f / %.2f, factor 5: wall force %.2f (weight %.0f), KE %.3g\n",
              za, zb, fb.mean, kWeight, fb.ke);
  EXPECT_NEAR(fb.now, kWeight, 0.01 * kWeight);
  EXPECT_NEAR(fb.mean, kWeight, 0.01 * kWeight);
  // One seed's packings differ grain by grain; their surfaces agree within a
  // quarter of a grain diameter (docs/MODEL.md §8: 74-80 over seeds).
  EXPECT_NEAR(zb, za, 1.5);
  EXPECT_GE(zb, 74.0);
  EXPECT_LE(zb, 80.0);
}

// The pre-shake always steps the run's dt: with it the factor changes only
// the settling stages' count of steps.
TEST(StepPlanPreparation, FactorScalesOnlyTheSettlingStages) {
  SceneDef s = scenes::Maeno1995();
  s.init.preshake_periods = 4;
  const StepPlan one = StepPlan::For(s);
  s.init.settle_dt_factor = 5.0;
  const StepPlan five = StepPlan::For(s);
  EXPECT_EQ(one.settle_dt, one.dt);
  EXPECT_EQ(five.dt, one.dt);
  EXPECT_EQ(five.preshake_steps, one.preshake_steps);
  EXPECT_EQ(one.preshake_steps, std::lround(4 * 2 * std::numbers::pi / s.init.preshake_omega / one.dt));
  EXPECT_EQ(five.drag_steps, std::lround(s.init.drag_time / (5.0 * one.dt)));
  EXPECT_EQ(five.free_steps, std::lround(s.init.free_settle_time / (5.0 * one.dt)));
  EXPECT_EQ(five.PreparationSteps(), five.drag_steps + five.free_steps + five.preshake_steps);
}

// ---- Lift-off of a single grain ----

struct LiftOff {
  double min_force = 0.0;     // smallest wall + plate force while in contact so far
  double first_phase = -1.0;  // phase omega t (mod 2 pi) of the first step without contact
  long flight_steps = 0;      // steps of that first flight
  long contact_steps = 0;
};

SceneDef SingleGrain(GrainShape shape, WallKind walls, double gamma_drive) {
  SceneDef s = scenes::Bare(1, shape);
  s.grains.disc_radius = 3.0;
  s.vessel.walls = walls;
  s.gravity.enabled = true;
  s.plate.enabled = walls == WallKind::kDiscs;
  s.drive.enabled = true;
  s.drive.gamma = gamma_drive;
  s.drive.omega = 3.0;
  return s;
}

// Starts at the lowest point of the sinusoid (phase 3 pi / 2: the vessel is at
// rest with acceleration Gamma g up), with the grain settled beforehand under
// the effective gravity (1 + Gamma) g of that instant, so nothing jolts. Then
// the vessel follows z_v = a sin(omega t) at full amplitude for `periods`.
LiftOff Vibrate(GrainShape shape, WallKind walls, double gamma_drive, int periods) {
  const SceneDef s = SingleGrain(shape, walls, gamma_drive);
  SceneDef heavy = s;
  heavy.gravity.g = (1.0 + gamma_drive) * s.gravity.g;
  World settle(heavy);
  settle.PlaceGrain(0, 44.0, 8.0, 0.3, 0.0, 0.0);
  settle.Refresh();
  settle.SetDrag(2.0);
  settle.Steps(std::lround(15.0 / settle.dt()));
  settle.SetDrag(0.0);
  settle.Steps(std::lround(5.0 / settle.dt()));

  World world(s);
  VesselMotion m;
  m.omega = s.drive.omega;
  m.amplitude = gamma_drive * s.gravity.g / (m.omega * m.omega);
  world.SetVesselMotion(m);
  const double period = 2 * std::numbers::pi / m.omega;
  world.SetTime(0.75 * period);
  ParticleArrays& p = world.mutable_particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] = settle.particles().x[i];
    p.z[i] = settle.particles().z[i] + world.vessel_z();  // z_v = -a here
    p.vx[i] = p.vz[i] = 0.0;
  }
  world.Refresh();
  LiftOff r;
  r.min_force = world.wall_vertical_force();
  const long steps = std::lround(periods * period / world.dt());
  bool flying = false;
  for (long n = 0; n < steps; ++n) {
    world.Step();
    const double f = world.wall_vertical_force();
    if (f == 0.0) {  // exactly zero: no contact with any wall disc, the floor or the plate
      if (r.first_phase < 0.0) {
        r.first_phase = std::fmod(m.omega * world.time(), 2 * std::numbers::pi);
        flying = true;
      }
      if (flying) ++r.flight_steps;
    } else {
      if (flying) flying = false;
      if (r.first_phase < 0.0) {
        ++r.contact_steps;
        r.min_force = std::min(r.min_force, f);
      }
    }
  }
  return r;
}

struct Variant {
  const char* name;
  GrainShape shape;
  WallKind walls;
};
const Variant kVariants[] = {
    {"disc on flat floor", GrainShape::kDisc, WallKind::kFlat},
    {"disc on vessel discs", GrainShape::kDisc, WallKind::kDiscs},
    {"Poeschel grain on flat floor", GrainShape::kPoeschel, WallKind::kFlat},
    {"Poeschel grain on vessel discs", GrainShape::kPoeschel, WallKind::kDiscs},
};

// docs/MODEL.md §8: at Gamma = 0.8 the vessel never accelerates downwards faster than
// 0.8 g, so the grain keeps pressing on the bottom with at least 0.2 of its weight.
TEST(LiftOff, NeverLeavesAtGammaPointEight) {
  for (const Variant& v : kVariants) {
    const LiftOff r = Vibrate(v.shape, v.walls, 0.8, 10);
    const double weight = (v.shape == GrainShape::kDisc ? 1 : 5) * 9.8;
    std::printf("%s, Gamma 0.8, 10 periods: min contact force %.3f (0.2 of weight %.3f), first lift-off phase %.3f\n",
                v.name, r.min_force, 0.2 * weight, r.first_phase);
    EXPECT_LT(r.first_phase, 0.0) << v.name << " left the bottom";
    // Quasi-static: the minimum force is (1 - 0.8) m g up to the small internal
    // rocking of the soft contacts; it must stay clearly positive.
    EXPECT_GT(r.min_force, 0.1 * weight) << v.name;
  }
}

// docs/MODEL.md §8: at Gamma = 2 the grain first loses contact where the vessel's
// downward acceleration reaches g: a omega^2 sin(omega t) = g, sin = 1 / Gamma,
// phase pi / 6 for a rigid grain on a rigid bottom.
TEST(LiftOff, FirstLeavesNearSinEqualsOneOverGamma) {
  const double expected = std::asin(1.0 / 2.0);
  for (const Variant& v : kVariants) {
    const LiftOff r = Vibrate(v.shape, v.walls, 2.0, 2);
    std::printf(
        "%s, Gamma 2: first lift-off at phase %.4f rad (sin %.4f; rigid prediction %.4f, sin 0.5), "
        "flight %ld steps\n",
        v.name, r.first_phase, std::sin(r.first_phase), expected, r.flight_steps);
    ASSERT_GE(r.first_phase, 0.0) << v.name << " never left";
    if (v.shape == GrainShape::kDisc) {
      // One sub-particle on a contact with omega_0 = sqrt(600) = 24.5 >> omega = 3:
      // the quasi-static lag (omega / omega_0)^2 and gamma / k is a few 1e-3 rad
      // (a 1D oscillator model gives 0.5276, measured 0.5296); 0.02 rad bounds it.
      EXPECT_NEAR(r.first_phase, expected, 0.02) << v.name;
    } else {
      // A Poeschel grain ends up standing on its centre disc alone (the ring
      // contacts open first), a soft support with omega_0 = sqrt(600 / 5) = 11,
      // only 3.7 omega: the bounce on that spring delays the loss of the last
      // contact. A rigid 5-mass grain on the settled piecewise-linear contact
      // stiffness (1D model) leaves at 0.649 rad; measured 0.62-0.68. So the
      // rigid-bottom prediction is a lower bound, reached within 0.2 rad.
      EXPECT_GE(r.first_phase, expected) << v.name;
      EXPECT_LT(r.first_phase, expected + 0.2) << v.name;
    }
    // A real flight (a ~ 2.2, the grain flies for a good part of a period), not a blip.
    EXPECT_GT(r.flight_steps, 200) << v.name;
  }
}

// ---- Mirror symmetry ----

// Vessel and tube are symmetric about x = Dv / 2: the mirrored initial state
// x -> Dv - x, vx -> -vx must give the mirrored trajectory. Only round-off
// (Dv - x is not exact, sums run in another order) separates the two, and the
// collisions amplify it, so the run is kept short.
TEST(Mirror, MirroredInitialStateGivesMirroredTrajectory) {
  SceneDef s = scenes::Maeno1995(5.0, 3.0, 24.0);
  s.grains.count = 40;
  s.measure = MeasureDef{};
  World a(s), b(s);
  PlaceGrainsOnLattice(a, 21);
  Random random(22);
  ParticleArrays& pa = a.mutable_particles();
  for (int g = 0; g < a.grain_count(); ++g) {  // shake it up: grains collide within the run
    const double vx = random.Uniform(-4, 4), vz = random.Uniform(-4, 4);
    for (int k = 0; k < 5; ++k) {
      pa.vx[5 * g + k] += vx;
      pa.vz[5 * g + k] += vz;
    }
  }
  ParticleArrays& pb = b.mutable_particles();
  const double dv = s.vessel.width;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    pb.x[i] = dv - pa.x[i];
    pb.z[i] = pa.z[i];
    pb.vx[i] = -pa.vx[i];
    pb.vz[i] = pa.vz[i];
  }
  for (World* w : {&a, &b}) {
    w->SetVesselMotion(CaseDrive(*w));
    w->SetTime(0.0);
    w->Refresh();
  }
  double worst = 0.0;
  int contacts = 0;
  for (int n = 0; n < 2000; ++n) {
    a.Step();
    b.Step();
    for (std::size_t i = 0; i < pa.size(); ++i) {
      worst = std::max({worst, std::abs(pb.x[i] - (dv - pa.x[i])), std::abs(pb.z[i] - pa.z[i]),
                        std::abs(pb.vx[i] + pa.vx[i]), std::abs(pb.vz[i] - pa.vz[i])});
    }
    if (n % 20 == 0) {
      const PairList& pairs = a.neighbours().mobile();
      for (std::size_t q = 0; q < pairs.size(); ++q) {
        const int i = pairs.i[q], j = pairs.j[q];
        if (std::hypot(pa.x[j] - pa.x[i], pa.z[j] - pa.z[i]) < pa.radius[i] + pa.radius[j]) ++contacts;
      }
    }
  }
  std::printf("mirror: 2000 steps, %d sampled grain contacts, max deviation from the mirror image %.2e\n", contacts,
              worst);
  EXPECT_GT(contacts, 100);
  // Round-off (2e-11 after the first contacts) grows ~30-fold through the
  // collisions of 2 time units (measured 7.5e-10); an asymmetric force (a wrong
  // sign or wall position) would show at >= 1e-3.
  EXPECT_LT(worst, 1e-8);
}

}  // namespace
}  // namespace vibrobed
