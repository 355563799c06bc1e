// Analytic checks of the bed measurements (core/measure/bed_measures.hpp):
// lattice packing, zero temperature of a rigid translation, the stress of a
// settled bed against the weight above, the force on the tube's columns
// against the force the columns put into the World, the flux of a moving
// lattice, and that an unnamed measurement is never built nor evaluated.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core_test_util.hpp"
#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/measure/bed_measurer.hpp"

namespace vibrobed::testing {
namespace {

// A square lattice of composite grains (reference shape, orientation 0): n x m sites of spacing s.
void Lattice(int n, int m, double s, double rc, double rr, ParticleArrays& p, GrainState& g, double vx, double vz) {
  p = ParticleArrays{};
  g = GrainState{};
  const double arm = rc + rr;
  for (int j = 0; j < m; ++j) {
    for (int i = 0; i < n; ++i) {
      const double cx = (i + 0.5) * s, cz = (j + 0.5) * s;
      const double dx[5] = {0, arm, 0, -arm, 0}, dz[5] = {0, 0, arm, 0, -arm};
      for (int k = 0; k < 5; ++k) {
        p.x.push_back(cx + dx[k]);
        p.z.push_back(cz + dz[k]);
        p.radius.push_back(k == 0 ? rc : rr);
      }
      g.x.push_back(cx);
      g.z.push_back(cz);
      g.vx.push_back(vx);
      g.vz.push_back(vz);
      g.mass.push_back(5.0);
    }
  }
}

TEST(BedMeasures, PackingFractionOfASquareLatticeOfGrains) {
  ParticleArrays p;
  GrainState g;
  Lattice(6, 4, 9.0, 3.0, 0.5, p, g, 0.0, 0.0);
  const ContactSet none;
  // The whole lattice: each 9 x 9 cell holds one grain of area pi (3^2 + 4 0.5^2) = 10 pi.
  const auto all = MeasureRegion({Box{0, 54, 0, 36}}, p, g, none);
  EXPECT_NEAR(all[kPackingFraction], 10.0 * std::numbers::pi / 81.0, 1e-14);
  // A union of two disjoint boxes of one lattice cell each.
  const auto two = MeasureRegion({Box{0, 9, 0, 9}, Box{27, 36, 18, 27}}, p, g, none);
  EXPECT_NEAR(two[kPackingFraction], 10.0 * std::numbers::pi / 81.0, 1e-14);
  // No contacts and no motion: no stress.
  EXPECT_EQ(all[kPressure], 0.0);
}

TEST(BedMeasures, RigidTranslationHasZeroTemperature) {
  ParticleArrays p;
  GrainState g;
  Lattice(5, 5, 8.0, 3.0, 0.5, p, g, 1.3, -0.7);
  const auto v = MeasureRegion({Box{0, 40, 0, 40}}, p, g, ContactSet{});
  EXPECT_NEAR(v[kTemperature], 0.0, 1e-24);
  EXPECT_NEAR(v[kStressXX], 0.0, 1e-24);
  EXPECT_NEAR(v[kStressZZ], 0.0, 1e-24);
  // Two grains at +-u about a zero mean: T = |u|^2 / 2 (2D, per degree of freedom, per unit mass).
  Lattice(2, 1, 8.0, 3.0, 0.5, p, g, 0.0, 0.0);
  g.vx = {0.3, -0.3};
  g.vz = {0.4, -0.4};
  const auto t = MeasureRegion({Box{0, 16, 0, 8}}, p, g, ContactSet{});
  EXPECT_NEAR(t[kTemperature], 0.25 / 2.0, 1e-15);
  // Kinetic stress: sum M dv dv / A = 2 * 5 * (0.09, 0.12, 0.16) / 128.
  EXPECT_NEAR(t[kStressXX], 10 * 0.09 / 128, 1e-15);
  EXPECT_NEAR(t[kStressXZ], 10 * 0.12 / 128, 1e-15);
  EXPECT_NEAR(t[kStressZZ], 10 * 0.16 / 128, 1e-15);
}

TEST(BedMeasures, SegmentFractionClipsToTheBox) {
  const Box b{0, 1, 0, 1};
  EXPECT_DOUBLE_EQ(SegmentFractionInside(b, -1, 0.5, 2, 0.5), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(SegmentFractionInside(b, 0.25, 0.25, 0.75, 0.75), 1.0);
  EXPECT_DOUBLE_EQ(SegmentFractionInside(b, 2, 2, 3, 3), 0.0);
  EXPECT_DOUBLE_EQ(SegmentFractionInside(b, 0.5, -1, 0.5, 1), 0.5);
}

// A settled bed of composite grains between flat walls (no vertical wall
// force, so the weight goes to the floor only).
SceneDef SettledBedScene() {
  SceneDef s = scenes::Maeno1995();
  s.vessel.walls = WallKind::kFlat;
  s.grains.count = 100;
  s.drive.enabled = false;
  // Settled under drag to the end: the bed is at rest up to the drag's creep.
  s.init.drag_time = 40.0;
  s.init.free_settle_time = 0.0;
  return s;
}

TEST(BedMeasures, StaticBedVerticalStressIsTheWeightAbove) {
  const SceneDef scene = SettledBedScene();
  World world(scene);
  ASSERT_TRUE(PrepareInitialState(world, 3));
  GrainState g;
  ContactSet c;
  GatherGrains(world, g);
  GatherContacts(world, g, c);
  const double width = scene.vessel.width, weight = 5.0 * scene.gravity.g;
  // Slabs across the whole width, away from the floor (whose flat-wall reaction is not a listed contact).
  for (double z1 : {10.0, 18.0, 26.0}) {
    const double z2 = z1 + 8.0;
    // Force balance of the grains above height z: the contacts crossing z carry their weight, so the slab mean
    // of s_zz is (1 / (W h)) int_z1^z2 W_above(z) dz.
    double integral = 0.0;
    for (std::size_t k = 0; k < g.z.size(); ++k) integral += weight * std::clamp(g.z[k] - z1, 0.0, z2 - z1);
    const double expected = integral / (width * (z2 - z1));
    const auto v = MeasureRegion({Box{0, width, z1, z2}}, world.particles(), g, c);
    // Tolerance: 2 % of the whole bed's weight per width. The identity is exact for a bed at rest;
    // what is left of the settling motion (inertia, dashpots, drag) is a small fraction of the weight.
    const double scale = weight * static_cast<double>(g.z.size()) / width;
    EXPECT_NEAR(v[kStressZZ], expected, 0.02 * scale) << "slab " << z1 << ".." << z2;
  }
}

TEST(BedMeasures, ColumnForceIsTheSumOfContactForcesOnItsDiscs) {
  SceneDef scene = scenes::Maeno1995(5.0, 3.0, 18.0);
  scene.grains.count = 120;
  scene.drive.enabled = false;
  scene.tube.hs = 15.0;
  scene.init.drag_time = 20.0;
  scene.init.free_settle_time = 5.0;
  scene.measure.tube_force = true;
  scene.measure.phases = 1;
  World world(scene);
  ASSERT_TRUE(PrepareInitialState(world, 5));
  // The World's own force evaluation with and without the tube: the difference is the columns' force on the grains.
  auto totals = [&](double& fx, double& fz) {
    world.Refresh();
    fx = fz = 0.0;
    for (std::size_t i = 0; i < world.particles().size(); ++i) {
      fx += world.particles().fx[i];
      fz += world.particles().fz[i];
    }
  };
  double fx_with = 0, fz_with = 0, fx_without = 0, fz_without = 0;
  totals(fx_with, fz_with);
  BedMeasurer measurer(scene, world.plan().steps_per_period);
  measurer.AddTubeForce(world, 0);
  measurer.EndPeriod();
  world.SetBodyActive(kTubeBody, false);
  totals(fx_without, fz_without);
  const BedMeasures m = measurer.Finish();
  const double on_columns_z = -(fz_with - fz_without);
  ASSERT_GT(std::abs(on_columns_z), 1.0) << "the bed must lean on the tube";
  EXPECT_NEAR(m.tube[kForceZInner].mean + m.tube[kForceZOuter].mean + m.tube[kForceZEnd].mean, on_columns_z,
              1e-9 * std::abs(fz_with));
  EXPECT_GE(m.tube[kForceNInner].mean, 0.0);
  EXPECT_GT(m.tube[kForceNOuter].mean, 0.0);
}

// A smooth (flat) column can carry a vertical force only at its lower end: on
// its straight faces the contact normal is horizontal, so the face forces'
// vertical parts are exactly zero and all the vertical load is the end's.
TEST(BedMeasures, FlatColumnFacesCarryNoVerticalForceTheEndDoes) {
  SceneDef scene = scenes::Maeno1995(5.0, 3.0, 18.0);
  scene.grains.count = 120;
  scene.drive.enabled = false;
  scene.tube.hs = 15.0;
  scene.tube.walls = WallKind::kFlat;
  scene.init.drag_time = 20.0;
  scene.init.free_settle_time = 5.0;
  scene.measure.tube_force = true;
  scene.measure.phases = 1;
  World world(scene);
  ASSERT_TRUE(PrepareInitialState(world, 5));
  world.Refresh();
  BedMeasurer measurer(scene, world.plan().steps_per_period);
  measurer.AddTubeForce(world, 0);
  measurer.EndPeriod();
  const BedMeasures m = measurer.Finish();
  EXPECT_EQ(m.tube[kForceZInner].mean, 0.0);
  EXPECT_EQ(m.tube[kForceZOuter].mean, 0.0);
  EXPECT_GT(m.tube[kForceNOuter].mean, 0.0) << "the bed presses on the columns";
  EXPECT_GT(std::abs(m.tube[kForceZEnd].mean), 1.0) << "grains under the columns' ends push on them";
}

TEST(BedMeasures, FluxOfALatticeMovingUpThroughTheMouth) {
  SceneDef scene = scenes::Maeno1995(5.0, 3.0, 30.0);
  scene.measure.mouth_flux = true;
  scene.measure.phases = 2;
  BedMeasurer measurer(scene, 100);
  // Grain centres on a lattice of spacing 5 inside the opening (x in 30..60: columns at 31, 36, ..., 56, six
  // of them), rows below Hs = 45; the lattice moves up by v dt = 0.25 per step for 100 steps: 25 length,
  // i.e. five rows of six cross z = 45 (density 1/25 x width 30 x v t 25 = 30).
  std::vector<double> x, z;
  for (int j = 0; j < 10; ++j) {
    for (int i = 0; i < 6; ++i) {
      x.push_back(31.0 + 5.0 * i);
      z.push_back(44.9 - 5.0 * j);
    }
  }
  // Two grains outside the opening never count.
  x.push_back(10.0), z.push_back(40.0);
  x.push_back(80.0), z.push_back(40.0);
  measurer.TrackFlux(x, z, 0);
  for (int step = 0; step < 100; ++step) {
    for (double& zi : z) zi += 0.25;
    measurer.TrackFlux(x, z, step < 50 ? 0 : 1);
  }
  measurer.EndPeriod();
  const BedMeasures m = measurer.Finish();
  EXPECT_DOUBLE_EQ(m.mouth_flux_up.mean, 30.0);
  ASSERT_EQ(m.mouth_flux_up.phase_mean.size(), 2u);
  EXPECT_DOUBLE_EQ(m.mouth_flux_up.phase_mean[0] + m.mouth_flux_up.phase_mean[1], 30.0);
}

SceneDef TinyTubeCase() {
  SceneDef s = SmallPaperCase(7);
  s.measure.energy = false;
  s.measure.delta_z = true;
  s.run.periods = 3;
  return s;
}

TEST(BedMeasures, UnnamedMeasurementsAreNeitherBuiltNorEvaluated) {
  const std::int64_t built = BedMeasurer::instances(), evaluated = BedMeasurer::evaluations();
  const CaseResult r = RunCase(TinyTubeCase());
  ASSERT_EQ(r.status, CaseStatus::kDone) << r.reason;
  EXPECT_EQ(BedMeasurer::instances(), built);
  EXPECT_EQ(BedMeasurer::evaluations(), evaluated);
  EXPECT_EQ(r.bed.phases, 0);
  EXPECT_TRUE(r.bed.cell_mean[kPackingFraction].empty());
  EXPECT_TRUE(r.bed.tube[kForceZInner].phase_mean.empty());
}

TEST(BedMeasures, NamedMeasurementsAreComputedAndOnlyThose) {
  SceneDef s = TinyTubeCase();
  s.measure.tube_force = true;
  const std::int64_t built = BedMeasurer::instances(), evaluated = BedMeasurer::evaluations();
  const CaseResult r = RunCase(s);
  ASSERT_EQ(r.status, CaseStatus::kDone) << r.reason;
  EXPECT_EQ(BedMeasurer::instances(), built + 1);
  EXPECT_GT(BedMeasurer::evaluations(), evaluated);
  EXPECT_EQ(r.bed.phases, 4);
  EXPECT_TRUE(std::isfinite(r.bed.tube[kForceNOuter].mean));
  EXPECT_EQ(r.bed.tube[kForceNOuter].phase_mean.size(), 4u);
  // The fields were not named: no series, no cells.
  EXPECT_TRUE(r.bed.region[kInside][kPackingFraction].phase_mean.empty());
  EXPECT_TRUE(r.bed.cell_mean[kPackingFraction].empty());

  s.measure.tube_force = false;
  s.measure.fields = true;
  const CaseResult f = RunCase(s);
  ASSERT_EQ(f.status, CaseStatus::kDone) << f.reason;
  EXPECT_GT(f.bed.region[kBulk][kPackingFraction].mean, 0.3);
  EXPECT_LT(f.bed.region[kBulk][kPackingFraction].mean, 0.9);
  EXPECT_EQ(f.bed.cell_mean[kPackingFraction].size(), static_cast<std::size_t>(f.bed.nx * f.bed.nz));
  EXPECT_TRUE(std::isnan(f.bed.tube[kForceZInner].mean));
  // The state is the same bits with or without measuring.
  EXPECT_EQ(f.state_hash, r.state_hash);
}

}  // namespace
}  // namespace vibrobed::testing
