// Defaults: absent keys take the SceneDef struct defaults; every key reaches its member.
#include <gtest/gtest.h>

#include "scene_test_util.hpp"

namespace vibrobed::scene::testing {
namespace {

TEST(SceneDefaults, EmptyFileGivesStructDefaults) { ExpectSameDef(BuildText(""), SceneDef{}); }

TEST(SceneDefaults, EmptySectionsGiveStructDefaults) {
  const SceneDef def = BuildText(
      "[scene]\n[grains]\n[contact]\n[vessel]\n[drive]\n[plate]\n[containment]\n[gravity]\n"
      "[run]\n[init]\n[neighbour]\n[measure]\n");
  ExpectSameDef(def, SceneDef{});
}

TEST(SceneDefaults, EmptyTubeSectionEnablesTubeWithDefaults) {
  SceneDef expected;
  expected.tube.enabled = true;
  ExpectSameDef(BuildText("[tube]\n"), expected);
}

// The defaults documented in docs/SCENES.md, written out, equal the struct.
TEST(SceneDefaults, DocumentedDefaultsEqualStruct) {
  const SceneDef def = BuildText(R"(
[scene]
name = "unnamed"
effects = ["vibration", "bottom_plate", "side_containment", "gravity", "internal_damping"]
measurements = []
[grains]
count = 200
shape = "poeschel"
centre_radius = 3.0
ring_radius = 0.5
disc_radius = 3.0
sub_mass = 1.0
[contact]
k = 600.0
gamma = 2.0
clip_tensile = false
[vessel]
walls = "discs"
width = 90.0
height = 135.0
wall_radius = 1.5
spacing = 3.0
[drive]
gamma = 5.0
omega = 3.0
ramp_periods = 3.0
[plate]
k = 1200.0
[containment]
k = 1200.0
[gravity]
g = 9.8
[run]
periods = 40.0
transient_periods = 5
dt = 1.0e-3
integrator = "verlet"
seed = 1
max_dt_fraction = 1.0
wall_time_limit_s = 0.0
[init]
lattice_spacing = 8.6
lattice_z0 = 6.0
lattice_rows = 0
clearance = 6.1
max_speed = 0.15
fill_height = 400.0
drag = 2.0
drag_time = 40.0
free_settle_time = 20.0
settle_dt_factor = 1.0
preshake_periods = 0
preshake_gamma = 6.0
preshake_omega = 3.0
[neighbour]
method = "verlet_list"
skin = 1.0
[measure]
snapshot_every = 0
snapshot_phases = []
strobe_phase = 0.0
)");
  ExpectSameDef(def, SceneDef{});
}

// Every key set to a non-default value lands in its own member.
TEST(SceneDefaults, EveryKeyReachesItsMember) {
  const SceneDef def = BuildText(R"(
[scene]
name = "all"
effects = ["gravity"]
measurements = ["delta_z", "flow", "monitors", "energy", "snapshots"]
[grains]
count = 150
shape = "disc"
centre_radius = 3.5
ring_radius = 0.75
disc_radius = 2.5
sub_mass = 2
[contact]
k = 500
gamma = 1.5
clip_tensile = true
[vessel]
walls = "flat"
width = 120
height = 300
wall_radius = 1.25
spacing = 2.5
[drive]
gamma = 6.5
omega = 4
ramp_periods = 1.5
[tube]
dc = 24
hs = 40
hc = 240
[plate]
k = 1000
[containment]
k = 900
[gravity]
g = 1.5
[run]
periods = 64
transient_periods = 7
dt = 5e-4
integrator = "gear"
seed = 9007199254740993
max_dt_fraction = 0.5
wall_time_limit_s = 3600
[init]
lattice_spacing = 9
lattice_z0 = 7
lattice_rows = 12
clearance = 5
max_speed = 0.2
fill_height = 500
drag = 3
drag_time = 30
free_settle_time = 10
settle_dt_factor = 2
preshake_periods = 10
preshake_gamma = 5.5
preshake_omega = 2.5
[neighbour]
method = "brute_force"
skin = 0.5
[measure]
snapshot_every = 4
snapshot_phases = [0, 0.25, 0.5]
strobe_phase = 0.75
)");
  EXPECT_EQ(def.name, "all");
  EXPECT_FALSE(def.drive.enabled);
  EXPECT_FALSE(def.plate.enabled);
  EXPECT_FALSE(def.containment.enabled);
  EXPECT_TRUE(def.gravity.enabled);
  EXPECT_FALSE(def.internal_damping);
  EXPECT_TRUE(def.measure.delta_z && def.measure.flow && def.measure.monitors && def.measure.energy);
  EXPECT_EQ(def.grains.count, 150);
  EXPECT_EQ(def.grains.shape, GrainShape::kDisc);
  EXPECT_EQ(def.grains.centre_radius, 3.5);
  EXPECT_EQ(def.grains.ring_radius, 0.75);
  EXPECT_EQ(def.grains.disc_radius, 2.5);
  EXPECT_EQ(def.grains.sub_mass, 2.0);
  EXPECT_EQ(def.contact.k, 500.0);
  EXPECT_EQ(def.contact.gamma, 1.5);
  EXPECT_TRUE(def.contact.clip_tensile);
  EXPECT_EQ(def.vessel.walls, WallKind::kFlat);
  EXPECT_EQ(def.vessel.width, 120.0);
  EXPECT_EQ(def.vessel.height, 300.0);
  EXPECT_EQ(def.vessel.wall_radius, 1.25);
  EXPECT_EQ(def.vessel.spacing, 2.5);
  EXPECT_EQ(def.drive.gamma, 6.5);
  EXPECT_EQ(def.drive.omega, 4.0);
  EXPECT_EQ(def.drive.ramp_periods, 1.5);
  EXPECT_TRUE(def.tube.enabled);
  EXPECT_EQ(def.tube.dc, 24.0);
  EXPECT_EQ(def.tube.hs, 40.0);
  EXPECT_EQ(def.tube.hc, 240.0);
  EXPECT_EQ(def.plate.k, 1000.0);
  EXPECT_EQ(def.containment.k, 900.0);
  EXPECT_EQ(def.gravity.g, 1.5);
  EXPECT_EQ(def.run.periods, 64.0);
  EXPECT_EQ(def.run.transient_periods, 7);
  EXPECT_EQ(def.run.dt, 5e-4);
  EXPECT_EQ(def.run.integrator, Integrator::kGear);
  EXPECT_EQ(def.run.seed, 9007199254740993ULL);
  EXPECT_EQ(def.run.max_dt_fraction, 0.5);
  EXPECT_EQ(def.run.wall_time_limit_s, 3600.0);
  EXPECT_EQ(def.init.lattice_spacing, 9.0);
  EXPECT_EQ(def.init.lattice_z0, 7.0);
  EXPECT_EQ(def.init.lattice_rows, 12);
  EXPECT_EQ(def.init.clearance, 5.0);
  EXPECT_EQ(def.init.max_speed, 0.2);
  EXPECT_EQ(def.init.fill_height, 500.0);
  EXPECT_EQ(def.init.drag, 3.0);
  EXPECT_EQ(def.init.drag_time, 30.0);
  EXPECT_EQ(def.init.free_settle_time, 10.0);
  EXPECT_EQ(def.init.settle_dt_factor, 2.0);
  EXPECT_EQ(def.init.preshake_periods, 10);
  EXPECT_EQ(def.init.preshake_gamma, 5.5);
  EXPECT_EQ(def.init.preshake_omega, 2.5);
  EXPECT_EQ(def.neighbour.method, NeighbourMethod::kBruteForce);
  EXPECT_EQ(def.neighbour.skin, 0.5);
  EXPECT_EQ(def.measure.snapshot_every, 4);
  EXPECT_EQ(def.measure.snapshot_phases, (std::vector<double>{0.0, 0.25, 0.5}));
  EXPECT_EQ(def.measure.strobe_phase, 0.75);
}

TEST(SceneDefaults, IntegersAreAcceptedForFloatKeys) {
  const SceneDef def = BuildText("[drive]\ngamma = 6\n[run]\ndt = 0.001\nperiods = 20\n");
  EXPECT_EQ(def.drive.gamma, 6.0);
  EXPECT_EQ(def.run.periods, 20.0);
}

TEST(SceneDefaults, DottedAndInlineTablesAreTheSameKeys) {
  const SceneDef def = BuildText("drive.omega = 4.0\ngrains = { count = 120 }\n");
  EXPECT_EQ(def.drive.omega, 4.0);
  EXPECT_EQ(def.grains.count, 120);
}

TEST(SceneDefaults, DocumentKeepsTextAndSourceName) {
  const std::string text = "# hello\n[drive]\nomega = 4.0\n";
  const SceneDocument doc = SceneDocument::FromText(text, "hello.toml");
  EXPECT_EQ(doc.text(), text);
  EXPECT_EQ(doc.source_name(), "hello.toml");
}

}  // namespace
}  // namespace vibrobed::scene::testing
