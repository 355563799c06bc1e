// Restitution coefficient and contact time of single binary collisions
// (docs/MODEL.md §2 and 8): one disc against an immovable vessel disc, two free discs,
// one disc on the one-sided plate. Both integrators, three time steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <tuple>

#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"
#include "vibrobed/testing/single_contact.hpp"

namespace vibrobed {
namespace {

using experiments::Bounce;
using experiments::Collide;
using Target = experiments::ContactTarget;

const char* Name(Target t) {
  return t == Target::kWallDisc ? "wall disc" : t == Target::kFreeDisc ? "free discs" : "plate";
}

// Worst error over contact starts spread across one step: the O(dt) error
// depends on where in a step the contact begins and ends, the maximum over
// phases is the error bound that must shrink with dt.
struct Errors {
  double e = 0.0, time = 0.0, dt = 0.0;
};
Errors WorstErrors(Target target, Integrator integrator, double dt_target) {
  const experiments::ContactExpectation ref = experiments::AnalyticContact(target);
  Errors err;
  constexpr int kPhases = 32;
  for (int k = 0; k < kPhases; ++k) {
    const Bounce b = Collide(target, integrator, dt_target, 5.0 + (k + 0.5) / kPhases);
    EXPECT_TRUE(std::isfinite(b.e) && std::isfinite(b.time)) << "no complete contact, phase " << k;
    err.e = std::max(err.e, std::abs(b.e - ref.e));
    err.time = std::max(err.time, std::abs(b.time - ref.time) / ref.time);
    err.dt = b.dt;
  }
  return err;
}

std::string CaseName(const ::testing::TestParamInfo<std::tuple<Target, Integrator>>& param_info) {
  const Target target = std::get<0>(param_info.param);
  const char* name = target == Target::kWallDisc ? "WallDisc" : target == Target::kFreeDisc ? "FreeDiscs" : "Plate";
  return std::string(name) + (std::get<1>(param_info.param) == Integrator::kVerlet ? "Verlet" : "Gear");
}

class Restitution : public ::testing::TestWithParam<std::tuple<Target, Integrator>> {};

TEST_P(Restitution, MatchesSpecAndConvergesWithDt) {
  const auto [target, integrator] = GetParam();
  const double targets[] = {1e-3, 5e-4, 2.5e-4};
  Errors errs[3];
  for (int k = 0; k < 3; ++k) {
    errs[k] = WorstErrors(target, integrator, targets[k]);
    std::printf("[%s, %s] dt %.4e  |e - e_ref| %.3e  |t - t_ref|/t_ref %.3e\n", Name(target),
                integrator == Integrator::kVerlet ? "Verlet" : "Gear", errs[k].dt, errs[k].e, errs[k].time);
  }
  // docs/MODEL.md §5/8: within 3e-3 at dt = 1e-3 (absolute for e, relative for the contact time).
  EXPECT_LT(errs[0].e, 3e-3);
  EXPECT_LT(errs[0].time, 3e-3);
  // Converging: each halving of dt must reduce the worst error.
  for (int k = 1; k < 3; ++k) {
    EXPECT_LT(errs[k].e, errs[k - 1].e) << "dt " << errs[k].dt;
    EXPECT_LT(errs[k].time, errs[k - 1].time) << "dt " << errs[k].dt;
  }
}

INSTANTIATE_TEST_SUITE_P(AllTargets, Restitution,
                         ::testing::Combine(::testing::Values(Target::kWallDisc, Target::kFreeDisc, Target::kPlate),
                                            ::testing::Values(Integrator::kVerlet, Integrator::kGear)),
                         CaseName);

// docs/MODEL.md §8: a sub-particle dropped on the undamped plate rebounds to its height.
TEST(Plate, DroppedParticleReboundsToItsHeight) {
  for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
    SceneDef s = scenes::Bare(1, GrainShape::kDisc);
    s.plate.enabled = true;
    s.gravity.enabled = true;
    s.run.integrator = integrator;
    World world(s);
    const double h = 5.0;
    world.PlaceGrain(0, 10.0, h, 0.0, 0.0, 0.0);
    world.Refresh();
    const ParticleArrays& p = world.particles();
    bool bounced = false;
    double apex = -1.0;
    double lowest = h;
    // Fall time sqrt(2h/g) = 1.01; the second apex comes after ~2.02.
    for (long n = 0; n < 4000; ++n) {
      world.Step();
      lowest = std::min(lowest, p.z[0]);
      if (p.z[0] < 0.0) bounced = true;
      if (bounced && p.z[0] > 0.0) apex = std::max(apex, p.z[0]);
    }
    ASSERT_TRUE(bounced);
    std::printf("[%s] dropped from %.3f: rebound apex %.6f (rel. error %.2e), deepest %.4f\n",
                integrator == Integrator::kVerlet ? "Verlet" : "Gear", h, apex, (apex - h) / h, lowest);
    // The energy error of one plate contact is O(dt); the contact-test errors in e
    // (~1.3e-4 at v0 = 1, dt = 1e-3) give a height error of ~2.6e-4; 1e-3 is the
    // bound (3 times the e tolerance of docs/MODEL.md §5 would be 6e-3).
    EXPECT_NEAR(apex, h, 1e-3 * h);
    // Penetration: v0 / sqrt(k') = sqrt(2 g h / 1200) = 0.286 plus the gravity sag g/k'.
    EXPECT_NEAR(-lowest, std::sqrt(2 * 9.8 * h / 1200.0 + std::pow(9.8 / 1200.0, 2)) + 9.8 / 1200.0, 2e-3);
  }
}

// One overlap of depth delta per pair class, everything else apart: the force
// on the overlapping sub-particles is k delta along the line of centres, with
// the docs/MODEL.md §2 rest lengths c-c 6, c-r 3.5, r-r 1, c-v 4.5, r-v 2.
TEST(ContactLaw, RestLengthsPerPairClass) {
  constexpr double kDelta = 0.01;
  constexpr double kPi = std::numbers::pi;
  struct Case {
    const char* name;
    double x1, z1, th0, th1;  // grain 1 centre and the orientations
    int i, j;                 // overlapping sub-particles
  };
  // Grain 0 at the origin. Checked by hand: every other pair is at least 0.03 apart.
  const Case cases[] = {
      {"c-c", 6.0 - kDelta, 0.0, kPi / 4, kPi / 4, 0, 5},
      {"c-r", 7.0 - kDelta, 0.0, 0.0, kPi / 4, 1, 5},  // ring 1 of grain 0 at (3.5, 0)
      {"r-r", 8.0 - kDelta, 0.0, 0.0, 0.0, 1, 5 + 3},  // ring 3 of grain 1 points at -x
  };
  for (const Case& c : cases) {
    SceneDef s = scenes::Bare(2, GrainShape::kPoeschel);
    s.contact.gamma = 0.0;
    World world(s);
    world.PlaceGrain(0, 0.0, 0.0, c.th0, 0.0, 0.0);
    world.PlaceGrain(1, c.x1, c.z1, c.th1, 0.0, 0.0);
    world.Refresh();
    const ParticleArrays& p = world.particles();
    // Internal springs are at rest to round-off (forces ~1e-13); the contact gives 600 * 0.01 = 6.
    EXPECT_NEAR(p.fx[c.i], -600.0 * kDelta, 1e-9) << c.name;
    EXPECT_NEAR(p.fx[c.j], 600.0 * kDelta, 1e-9) << c.name;
    EXPECT_NEAR(p.fz[c.i], 0.0, 1e-9) << c.name;
    double others = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (static_cast<int>(k) != c.i && static_cast<int>(k) != c.j) others += std::abs(p.fx[k]) + std::abs(p.fz[k]);
    }
    EXPECT_LT(others, 1e-9) << c.name << ": only one pair may overlap";
  }
  // Grain against the vessel's bottom disc at (45, 0).
  struct WallCase {
    const char* name;
    double cx, cz, th;
    int i;
  };
  const WallCase wall_cases[] = {
      {"c-v", 45.0, 4.5 - kDelta, kPi / 4, 0}, {"r-v", 45.0, 2.0 - kDelta + 3.5, -kPi / 2, 1},  // ring 1 points down
  };
  for (const WallCase& c : wall_cases) {
    SceneDef s = scenes::Bare(1, GrainShape::kPoeschel);
    s.contact.gamma = 0.0;
    s.vessel.walls = WallKind::kDiscs;
    World world(s);
    world.PlaceGrain(0, c.cx, c.cz, c.th, 0.0, 0.0);
    world.Refresh();
    const ParticleArrays& p = world.particles();
    EXPECT_NEAR(p.fz[c.i], 600.0 * kDelta, 1e-9) << c.name;
    EXPECT_NEAR(p.fx[c.i], 0.0, 1e-9) << c.name;
    EXPECT_NEAR(world.wall_vertical_force(), 600.0 * kDelta, 1e-9) << c.name;
  }
}

// The plate and the side backstops act on sub-particle centres with k' = 1200,
// the plate only below the bottom line (docs/MODEL.md §2, 3).
TEST(ContactLaw, PlateAndContainmentAreOneSided) {
  SceneDef s = scenes::Bare(4, GrainShape::kDisc);
  s.plate.enabled = true;
  s.containment.enabled = true;
  World world(s);
  world.PlaceGrain(0, 10.0, -0.01, 0, 0, 0);  // below the bottom line
  world.PlaceGrain(1, 20.0, 0.01, 0, 0, 0);   // above: no force (no pull down)
  world.PlaceGrain(2, -0.02, 30.0, 0, 0, 0);  // left of x = 0
  world.PlaceGrain(3, 90.03, 30.0, 0, 0, 0);  // right of Dv = 90
  world.Refresh();
  const ParticleArrays& p = world.particles();
  EXPECT_NEAR(p.fz[0], 1200 * 0.01, 1e-9);
  EXPECT_EQ(p.fz[1], 0.0);
  EXPECT_NEAR(p.fx[2], 1200 * 0.02, 1e-9);
  EXPECT_NEAR(p.fx[3], -1200 * 0.03, 1e-9);
  EXPECT_NEAR(world.wall_vertical_force(), 12.0, 1e-9);
}

// docs/MODEL.md §2: the dashpot is not clipped by default; a separating pair with a
// small overlap attracts. With clip_tensile the contact never attracts.
TEST(ContactLaw, DashpotTensileUnlessClipped) {
  for (bool clip : {false, true}) {
    SceneDef s = scenes::Bare(2, GrainShape::kDisc);
    s.contact.clip_tensile = clip;
    World world(s);
    world.PlaceGrain(0, 0.0, 0.0, 0, -0.5, 0);
    world.PlaceGrain(1, 6.0 - 1e-3, 0.0, 0, 0.5, 0);  // overlap 1e-3, separating at 1
    world.Refresh();
    // f = k (d - l) + gamma vn = -0.6 + 2 = +1.4 pulls the discs together.
    const double expected = clip ? 0.0 : 1.4;
    EXPECT_NEAR(world.particles().fx[0], expected, 1e-9) << "clip " << clip;
    EXPECT_NEAR(world.particles().fx[1], -expected, 1e-9) << "clip " << clip;
  }
}

// docs/MODEL.md §2: a pair closer than 1e-12 is skipped, so coincident centres give no NaN.
TEST(ContactLaw, CoincidentPairIsSkipped) {
  SceneDef s = scenes::Bare(2, GrainShape::kDisc);
  World world(s);
  world.PlaceGrain(0, 1.0, 1.0, 0, 0, 0);
  world.PlaceGrain(1, 1.0, 1.0, 0, 0, 0);
  world.Refresh();
  EXPECT_EQ(world.particles().fx[0], 0.0);
  EXPECT_EQ(world.particles().fz[1], 0.0);
  world.Steps(10);
  EXPECT_FALSE(world.CheckHealth().has_value());
}

}  // namespace
}  // namespace vibrobed
