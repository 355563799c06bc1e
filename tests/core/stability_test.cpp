// Numerical stability of the hard cases: the corners of the paper's grid, the
// drive beyond it, a dense bed, dt at the stability limit, extreme impacts and
// a wedged grain. Every case must stay finite, keep every grain intact (every
// internal spring strain below the scene's torn_strain), stay inside the
// vessel and close its energy budget. Measured values are printed (max strain,
// energy residual, runtime) so they can be reported; see docs/ACCURACY.md.
//
// About "intact": docs/MODEL.md §7.3 calls a grain torn above strain 0.5, but this soft
// model compresses centre-ring springs to 0.51-0.74 against the rough side
// walls at Gamma 5-7, omega 3 and recovers; the paper scenes use torn_strain
// 0.9 (campaigns/scenes/maeno1995.toml). The tests assert the scene's
// torn_strain and print the strain so the margin to 0.5 stays visible.
// Intact also means not folded: a ring disc pushed past its centre disc can
// settle on the opposite ring with every spring at rest, which the strain
// criterion cannot see (World::CountFoldedGrains, recorded per case as
// max_folded_grains). The soft model folds a few grains at Gamma 7, omega 3
// whatever the dt; that corner tolerates them, no other case does.
//
// Where the model itself breaks (Gamma 10, omega 2 tears grains at any dt)
// the test asserts what must then hold: the case fails cleanly, with the
// reason and the step, and the failure is the same at dt / 4.
//
// Tests named StabilityLong.* are in the ctest label "long" (full 40-period
// cases, 2-13 s each in a Release build); Stability.* are cheap (< 1.5 s each
// in Release, < 6 s with the sanitizers).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>

#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

// The budget residual of a healthy case at dt = 1e-3 is an O(dt^2) drift of
// order 1e-4-1e-3 of the energy turned over (energy_test, docs/ACCURACY.md);
// a missing power term or an instability gives >= 1e-2 (the case fails at 0.5).
constexpr double kResidualAtDefaultDt = 1e-2;

// At most a few grain centres poke past the soft side backstops or the plate
// at a strobe (1 seen at Gamma 7, omega 3); an escaped grain stays out, and
// grains far outside fail the case (CheckHealth). Recorded, docs/MODEL.md §3.
constexpr int kMaxOutsideAtAStrobe = 3;

SceneDef Paper(double gamma, double omega, double dc) {
  SceneDef s = scenes::Maeno1995(gamma, omega, dc);
  s.measure.energy = true;
  s.measure.monitors = true;  // includes the fold count at every period end (World::CountFoldedGrains)
  return s;
}

// Runs the case and checks the four stability properties; prints what it
// measured. `allowed_folds`: folded grains tolerated at a period end (0 but
// for the one grid corner where the soft model folds a few; see there).
CaseResult RunAndCheck(const std::string& name, const SceneDef& s, int allowed_folds = 0,
                       double residual_bound = kResidualAtDefaultDt) {
  const CaseResult r = RunCase(s);
  const CaseMonitors& m = r.monitors;
  const int folded = m.max_folded_grains;
  std::printf(
      "[%s] %s in %.1f s (dt %.5g, %ld + %ld steps): max strain %.3f (torn_strain %.2f), energy residual "
      "%.2e, grains outside max %d, containment %ld, tunnelling max %d, below bottom max %d, dz %.2f, I %.0f\n",
      name.c_str(), StatusName(r.status), r.wall_s, r.dt, r.settle_steps, r.steps, m.max_spring_strain,
      s.run.torn_strain, m.energy_residual, m.max_grains_outside, m.containment_activations, m.max_tunnelling,
      m.max_below_bottom, r.delta_z_mean, r.I);
  std::printf(
      "[%s]   max overlaps c-c %.3f c-r %.3f r-r %.3f c-v %.3f r-v %.3f plate %.3f; folded grains max %d "
      "over %zu period ends%s%s\n",
      name.c_str(), m.max_overlap[0], m.max_overlap[1], m.max_overlap[2], m.max_overlap[3], m.max_overlap[4],
      m.max_overlap[5], folded, r.strobe_time.size(), r.reason.empty() ? "" : "; reason: ", r.reason.c_str());
  // Numerical health: the case ran to the end, finite, with a closed budget.
  EXPECT_EQ(r.status, CaseStatus::kDone) << name << ": " << r.reason << " at step " << r.fail_step;
  EXPECT_TRUE(std::isfinite(r.final_kinetic_energy)) << name;
  EXPECT_TRUE(std::isfinite(m.energy_residual)) << name;
  EXPECT_LT(m.energy_residual, residual_bound) << name << ": energy budget";
  // Model integrity: every grain intact (not torn, not folded) and inside.
  EXPECT_LT(m.max_spring_strain, s.run.torn_strain) << name << ": intact (torn)";
  EXPECT_LE(folded, allowed_folds) << name << ": intact (folded grains at a period end)";
  EXPECT_GT(r.strobe_time.size(), 1u) << name;
  EXPECT_LE(m.max_grains_outside, kMaxOutsideAtAStrobe) << name << ": inside";
  return r;
}

// ---------------------------------------------------------------- the paper's grid, its hardest corners

// Guards against: the most violent drive of the grid (a = 7.6, vessel speed
// 22.9) with the narrowest tube tearing grains against the walls, pushing
// them out of the vessel or unbalancing the energy budget over the full run.
// Three seeds. The soft model folds 0-4 of the 200 grains here (a ring disc
// driven past its own centre; 1-4 in 7 of 8 runs, at every dt tried from the
// limit down to 2.5e-4, so not an integration error): a few are tolerated and
// recorded (cases/max_folded_grains); an instability folds or tears many.
constexpr int kFoldsAtTheHardestCorner = 5;  // 2.5 % of the grains
TEST(StabilityLong, GridCornerGamma7Omega3Dc18) {
  for (const std::uint64_t seed : {1, 2, 3}) {
    SceneDef s = Paper(7.0, 3.0, 18.0);
    s.run.seed = seed;
    RunAndCheck("G7 w3 Dc18 seed " + std::to_string(seed), s, kFoldsAtTheHardestCorner);
  }
}

// Guards against: the fastest drive of the grid at its strongest acceleration
// (omega 5: the shortest period, 1257 steps per period) with the narrow tube.
TEST(StabilityLong, GridCornerGamma7Omega5Dc18) { RunAndCheck("G7 w5 Dc18", Paper(7.0, 5.0, 18.0)); }

// ---------------------------------------------------------------- beyond the grid

// Guards against: a drive far beyond the grid (a = 24.5, vessel speed 49,
// twice the grid's largest) going non-finite or running on with broken
// grains. The soft frame (k = 600) cannot take this drive: a grain is torn
// (strain > 0.9) in period 2-3 whatever the dt. What must hold is that the
// case stops there, cleanly, with the reason and the step, before anything
// goes non-finite, and that the tear is the model's: it comes at dt 1e-3 and
// at dt / 4 alike, in the same periods.
TEST(StabilityLong, BeyondGridGamma10Omega2FailsCleanlyWhenTheModelTears) {
  for (const double dt : {1e-3, 2.5e-4}) {
    SceneDef s = Paper(10.0, 2.0, 18.0);
    s.run.dt = dt;
    char name[48];
    std::snprintf(name, sizeof name, "G10 w2 Dc18 dt %.2g", dt);
    const CaseResult r = RunCase(s);
    const double period = 2 * std::numbers::pi / s.drive.omega;
    const double fail_period = static_cast<double>(r.fail_step) * r.dt / period;  // fail_step counts from t = 0
    std::printf("[%s] %s at step %ld (period %.2f): %s; max strain %.3f, energy residual %.2e\n", name,
                StatusName(r.status), r.fail_step, fail_period, r.reason.c_str(), r.monitors.max_spring_strain,
                r.monitors.energy_residual);
    EXPECT_EQ(r.status, CaseStatus::kFailed) << name;
    EXPECT_NE(r.reason.find("torn apart"), std::string::npos) << name << ": " << r.reason;
    EXPECT_GT(fail_period, 1.0) << name;  // not while settling or in the first period of the ramp
    EXPECT_LT(fail_period, 4.0) << name;
    EXPECT_TRUE(std::isfinite(r.final_kinetic_energy)) << name;
    EXPECT_LT(r.monitors.energy_residual, kResidualAtDefaultDt) << name << ": energy budget up to the tear";
  }
}

// Guards against: a fast, weak drive (omega 8, a = 0.15, at lift-off) that
// resonates with the soft bed; 40 periods are 31 time units.
TEST(StabilityLong, BeyondGridGamma1Omega8) { RunAndCheck("G1 w8 Dc18", Paper(1.0, 8.0, 18.0)); }

// Guards against: twice the paper's grains (400) loading the bottom layer
// with twice the weight: deeper overlaps and larger strains at the bottom and
// the side walls, more contacts per sub-particle. The vessel and the tube are
// made taller (Hv 270, tube top 255) so the bed (settled ~160 high) stays
// inside. The paper's reference drive (Gamma 5, omega 3): the load is what is
// tested here, and at Gamma 7 the doubled weight folds 10-12 grains and
// pushes 10 centres below the bottom line (plate overlap 2.6-2.9; printed by
// the long label's log of earlier runs, docs/ACCURACY.md). Even at Gamma 5 the
// heaviest layer folds a grain now and then (0-1 per run at dt 1e-3 and at
// 5e-4 alike): up to 1 % is tolerated.
constexpr int kFoldsInTheDenseBed = 4;  // 1 % of 400
TEST(StabilityLong, DenseBedOf400Grains) {
  SceneDef s = Paper(5.0, 3.0, 30.0);
  s.grains.count = 400;
  s.vessel.height = 270.0;
  s.tube.hc = 210.0;
  ASSERT_GT(s.tube.hs + s.tube.hc, ExpectedTopGrainHeight(s) + 2 * s.grains.centre_radius);
  RunAndCheck("400 grains G5 w3 Dc30", s, kFoldsInTheDenseBed);
}

// ---------------------------------------------------------------- dt at the stability limit

// Guards against: a dt the guard accepts (0.9 x StableDtLimit, max_dt_fraction
// 1.0) blowing up in the paper case (Gamma 5, omega 3, Dc 30), 40 periods.
// Verlet's budget residual is a steady O(dt^2) drift: 2.2e-4 of the turnover
// over 20 periods at dt 1e-3, so ~200 times more at dt 0.015 (measured 5e-2);
// the bound 0.3 is below the failure criterion 0.5. (At Gamma 7, omega 3,
// Dc 18 the same dt is healthy too, residual 5e-2, strain 0.73, but grains
// fold there at any dt: see GridCornerGamma7Omega3Dc18.)
TEST(Stability, VerletAtNineTenthsOfTheLimit) {
  SceneDef s = Paper(5.0, 3.0, 30.0);
  s.run.max_dt_fraction = 1.0;
  s.run.dt = 0.9 * StableDtLimit(s);
  ASSERT_LE(ActualDt(s), s.run.max_dt_fraction * StableDtLimit(s));
  std::printf("Verlet limit 2/omega_max = %.5f, dt %.5f\n", StableDtLimit(s), ActualDt(s));
  RunAndCheck("Verlet 0.9 limit G5 w3 Dc30", s, 0, 0.3);
}

// Guards against: the Gear limit (1.1 / omega_max, about 0.55 of Verlet's)
// being too generous. Gear's budget residual is tiny (O(dt^4) away from
// contacts; 2.6e-5 per 2 periods at dt 0.008).
TEST(Stability, GearAtNineTenthsOfItsLimit) {
  SceneDef s = Paper(5.0, 3.0, 30.0);
  s.run.integrator = Integrator::kGear;
  s.run.dt = 0.9 * StableDtLimit(s);
  std::printf("Gear limit 1.1/omega_max = %.5f, dt %.5f\n", StableDtLimit(s), ActualDt(s));
  RunAndCheck("Gear 0.9 limit G5 w3 Dc30", s, 0, 0.05);
}

// Documents why Gear has its own limit: at 0.9 x Verlet's limit (which the
// guard used to accept for both) the Gear case blows up while settling.
TEST(Stability, GearAtVerletsLimitBlowsUp) {
  SceneDef s = Paper(5.0, 3.0, 30.0);
  s.run.integrator = Integrator::kGear;
  s.run.dt = 0.9 * 2.0 / MaxAngularFrequency(s);
  s.run.periods = 10;
  const CaseResult r = RunCase(s);
  std::printf("Gear at dt %.4f (0.9 x 2/omega_max): %s at step %ld: %s\n", r.dt, StatusName(r.status), r.fail_step,
              r.reason.c_str());
  EXPECT_EQ(r.status, CaseStatus::kFailed);
  EXPECT_GT(ActualDt(s), StableDtLimit(s));  // the guard now refuses it
}

// ---------------------------------------------------------------- single grains under extreme loads

// Largest relative vessel-frame speed of the grid: a omega = Gamma g / omega at Gamma 7, omega 3.
constexpr double kMaxVesselSpeed = 7.0 * 9.8 / 3.0;  // 22.9

double CurrentMaxStrain(const World& world) {
  const ParticleArrays& p = world.particles();
  const Bonds& b = world.bonds();
  double strain = 0.0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    const double d = std::hypot(p.x[b.j[k]] - p.x[b.i[k]], p.z[b.j[k]] - p.z[b.i[k]]);
    strain = std::max(strain, std::abs(d - b.rest[k]) / b.rest[k]);
  }
  return strain;
}

struct WorldRun {
  double max_strain = 0.0;    // over every force evaluation (monitors)
  double final_strain = 0.0;  // at the end
  double residual = 0.0;      // as CaseResult monitors.energy_residual, every 100 steps
  double seconds = 0.0;
  bool finite = true;
  int outside = 0;  // grains outside the vessel at the end (CountGrainsOutside)
  int folded = 0;   // grains folded at the end (World::CountFoldedGrains)
  std::string failure;
};

// Steps a World prepared by the caller; tracks the budget residual like the case runner.
WorldRun Track(World& world, long steps) {
  const auto start = std::chrono::steady_clock::now();
  WorldRun r;
  const double b0 = world.energy().Budget();
  double scale = 0.0;
  for (long n = 0; n < steps && !world.failure(); n += 100) {
    world.Steps(std::min(100L, steps - n));
    const EnergyAccount& e = world.energy();
    scale = std::max(scale, e.kinetic + e.elastic);
    const double turnover = scale + std::abs(e.wall_work) + e.dissipated;
    r.residual = std::max(r.residual, turnover > 0 ? std::abs(e.Budget() - b0) / turnover : 0.0);
  }
  const ParticleArrays& p = world.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    r.finite =
        r.finite && std::isfinite(p.x[i]) && std::isfinite(p.z[i]) && std::isfinite(p.vx[i]) && std::isfinite(p.vz[i]);
  }
  r.max_strain = world.monitors().max_spring_strain;
  r.final_strain = CurrentMaxStrain(world);
  r.outside = world.scene().vessel.walls == WallKind::kNone ? 0 : world.CountGrainsOutside();
  r.folded = world.CountFoldedGrains();
  if (world.failure()) r.failure = world.failure()->reason;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

void Print(const std::string& name, const WorldRun& r) {
  std::printf(
      "[%s] %.2f s: max strain %.3f, final strain %.3f, folded %d, energy residual %.2e, outside %d, "
      "finite %d%s%s\n",
      name.c_str(), r.seconds, r.max_strain, r.final_strain, r.folded, r.residual, r.outside, r.finite ? 1 : 0,
      r.failure.empty() ? "" : ", failure: ", r.failure.c_str());
}

SceneDef ImpactScene(int grains, WallKind walls) {
  SceneDef s = scenes::Bare(grains, GrainShape::kPoeschel);
  s.vessel.walls = walls;
  s.plate.enabled = walls == WallKind::kDiscs;
  s.containment.enabled = walls == WallKind::kDiscs;
  s.gravity.enabled = walls == WallKind::kDiscs;
  s.measure.energy = true;
  s.measure.monitors = true;
  s.run.torn_strain = 1e9;  // the strain is asserted here (against the paper scenes' 0.9), the world must not stop
  return s;
}

constexpr double kPaperTornStrain = 0.9;

// A single violent collision is the whole energy turnover of these scenes, so
// its O(dt^1.5-2) budget error is a larger fraction than in a bed: measured up
// to 9e-3 at dt 1e-3 (2.6e-3 at 5e-4, 7.6e-4 at 2.5e-4, grain-grain at 69). An
// instability gives O(1).
constexpr double kImpactResidual = 3e-2;

// Guards against: a head-on grain-grain collision far harder than any in the
// grid (relative speed 3 and 10 x the grid's largest vessel speed) going
// non-finite, breaking the energy budget, or tearing or folding a grain. The
// contact is resolved with <= 0.23 per step against rest lengths 1-6:
// numerically easy, but the soft frames are compressed hard. Free grains.
// At 10 x the grains do not bounce: they pass through each other (soft
// contacts; seen from a relative speed of ~120 at some orientations), and
// between ~150 and ~180 the strain exceeds 0.9 (0.93-0.98). Both are limits
// of the model (k = 600), not of the integration. At 10 x the grains come
// out intact (strain 0.34-0.57, not folded) but on the far side of each
// other: intact is asserted at 3 x and 10 x, bouncing at 3 x only.
TEST(Stability, HeadOnGrainImpacts) {
  for (const double factor : {3.0, 10.0}) {
    const double v = factor * kMaxVesselSpeed;
    for (const double theta : {0.0, std::numbers::pi / 8, std::numbers::pi / 4}) {
      World world(ImpactScene(2, WallKind::kNone));
      world.PlaceGrain(0, 0.0, 0.0, theta, 0.5 * v, 0.0);
      world.PlaceGrain(1, 10.0, 0.0, theta, -0.5 * v, 0.0);
      world.Refresh();
      const WorldRun r = Track(world, 300);  // the grains stay within |x| < 45 (the bare world's bounds)
      const bool passed = world.particles().x[0] > world.particles().x[5];
      char name[112];
      std::snprintf(name, sizeof name, "grain-grain head on at %.0f (%.0fx), theta %.2f%s", v, factor, theta,
                    passed ? ", PASSED THROUGH each other" : ", bounced");
      Print(name, r);
      EXPECT_TRUE(r.finite) << name;
      EXPECT_TRUE(r.failure.empty()) << name << ": " << r.failure;
      EXPECT_EQ(r.folded, 0) << name;
      EXPECT_LT(r.residual, kImpactResidual) << name;
      EXPECT_LT(r.max_strain, kPaperTornStrain) << name;
      if (factor <= 3.0) {
        EXPECT_FALSE(passed) << name;
      }
    }
  }
}

// Guards against: a grain hitting the vessel (bottom row and plate, or a side
// wall between two of its discs, and its backstop) far faster than any grain
// of the grid going non-finite, escaping through the wall or breaking the
// energy budget. Intact (strain below 0.9, not folded) and inside are asserted
// at 1.5 x the grid's largest vessel speed (34). Beyond ~2 x the soft frame
// cannot take it (printed, not asserted; docs/ACCURACY.md §5): from
// an impact speed of 50 a ring disc is pushed past its centre disc in 6-12 of
// 16 orientations and the grain ends folded, with every spring at rest length
// (strain 0.44-0.75: the torn criterion does not see it); at 10 x (229) a ring
// disc is driven almost onto its centre (strain 0.998) and at the side wall a
// crushed grain can end with its centre behind the wall line.
WorldRun WallImpact(double v, bool side, double theta, const char* tag) {
  SceneDef s = ImpactScene(1, WallKind::kDiscs);
  s.vessel.height = 600.0;  // the rebound flies (0.8 v)^2 / 2g high
  World world(s);
  if (side) {
    world.PlaceGrain(0, 20.0, 31.5, theta, -v, 0.0);  // at the side wall, between its discs at z 30 and 33
  } else {
    world.PlaceGrain(0, 45.0, 12.0, theta, 0.0, -v);  // onto the bottom row's disc at x = 45
  }
  world.Refresh();
  const WorldRun r = Track(world, 2000);
  const ParticleArrays& p = world.particles();
  std::printf("[%s %s impact at %.0f, theta %.2f] centre ends at x %.2f, z %.2f: ", tag, side ? "side-wall" : "bottom",
              v, theta, p.x[0], p.z[0]);
  Print("", r);
  return r;
}

TEST(Stability, WallImpacts) {
  for (const double factor : {1.5, 3.0, 10.0}) {
    const double v = factor * kMaxVesselSpeed;
    for (const bool side : {false, true}) {
      for (int k = 0; k < 8; ++k) {
        const double theta = k * std::numbers::pi / 16;
        char tag[32];
        std::snprintf(tag, sizeof tag, "%.1fx", factor);
        const WorldRun r = WallImpact(v, side, theta, tag);
        EXPECT_TRUE(r.finite) << tag << " theta " << theta;
        EXPECT_TRUE(r.failure.empty()) << tag << " theta " << theta << ": " << r.failure;
        EXPECT_LT(r.residual, kImpactResidual) << tag << " theta " << theta;
        if (factor <= 1.5) {
          EXPECT_LT(r.max_strain, kPaperTornStrain) << tag << " theta " << theta;
          EXPECT_EQ(r.folded, 0) << tag << " theta " << theta;
          EXPECT_EQ(r.outside, 0) << tag << " theta " << theta;
        }
      }
    }
  }
}

// Guards against: a sub-particle wedged in the notch between two touching
// wall discs (two nearly opposed contacts plus its springs: the stiffest
// configuration the Gershgorin bound allows for) becoming unstable or being
// squeezed through the wall. A grain is pressed into the notch between the
// bottom discs at x = 42 and 45, once with a ring disc pointing into it, once
// with its centre disc, under 14 x gravity (the weight of the ~13 grains
// above a bottom grain in the paper's bed) and shaken with the paper's
// strongest vessel motion (Gamma 7, omega 3 amplitude, 20 periods).
TEST(Stability, GrainWedgedBetweenWallDiscs) {
  for (const bool ring_first : {true, false}) {
    SceneDef s = ImpactScene(1, WallKind::kDiscs);
    s.gravity.g = 14 * 9.8;
    World world(s);
    VesselMotion m;
    m.omega = 3.0;
    m.amplitude = 7.0 * 9.8 / 9.0;
    m.ramp_up = 2 * std::numbers::pi / 3.0;
    world.SetVesselMotion(m);
    world.SetTime(0.0);
    const double notch_x = 43.5;
    if (ring_first) {  // ring 1 points down into the notch; r-v contact at 2.0 from both discs
      world.PlaceGrain(0, notch_x, std::sqrt(4.0 - 2.25) + 3.5, -std::numbers::pi / 2, 0.0, 0.0);
    } else {  // rings at 45 degrees, the centre disc sits in the notch; c-v contact at 4.5
      world.PlaceGrain(0, notch_x, std::sqrt(4.5 * 4.5 - 2.25), std::numbers::pi / 4, 0.0, 0.0);
    }
    world.Refresh();
    const long steps = std::lround(20 * 2 * std::numbers::pi / 3.0 / world.dt());
    const WorldRun r = Track(world, steps);
    const std::string name = ring_first ? "ring disc wedged" : "centre disc wedged";
    Print(name, r);
    const ParticleArrays& p = world.particles();
    std::printf(
        "[%s]   grain centre at x %.2f, z %.2f in the vessel frame; max overlaps r-v %.3f c-v %.3f plate %.3f\n",
        name.c_str(), p.x[0], p.z[0] - world.vessel_z(), world.monitors().max_overlap[kRingWall],
        world.monitors().max_overlap[kCentreWall], world.monitors().max_overlap[kPlate]);
    EXPECT_TRUE(r.finite) << name;
    EXPECT_TRUE(r.failure.empty()) << name << ": " << r.failure;
    EXPECT_EQ(r.outside, 0) << name;
    EXPECT_LT(r.max_strain, kPaperTornStrain) << name;
    EXPECT_EQ(r.folded, 0) << name;
    EXPECT_LT(r.residual, kResidualAtDefaultDt) << name;
    // Not squeezed through the bottom row: every sub-particle stays above the plate's reach.
    for (std::size_t i = 0; i < p.size(); ++i) EXPECT_GT(p.z[i] - world.vessel_z(), -1.0) << name << " sub " << i;
  }
}

}  // namespace
}  // namespace vibrobed
