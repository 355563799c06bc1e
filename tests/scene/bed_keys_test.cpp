// Scene keys of the bed measurements and of the tube's own walls
// (docs/SCENES.md, docs/MEASUREMENTS.md).
#include <gtest/gtest.h>

#include "scene_test_util.hpp"

namespace vibrobed::scene::testing {
namespace {

TEST(BedKeys, MeasurementsAndTheirKeysAreRead) {
  const SceneDef d = BuildText(
      "[scene]\nmeasurements = [\"fields\", \"mouth_flux\"]\n[tube]\ndc = 24.0\n"
      "[measure]\nphases = 8\nfield_cell = 4.5\nregion_height = 18.0\n");
  EXPECT_TRUE(d.measure.fields);
  EXPECT_FALSE(d.measure.tube_force);
  EXPECT_TRUE(d.measure.mouth_flux);
  EXPECT_EQ(d.measure.phases, 8);
  EXPECT_EQ(d.measure.field_cell, 4.5);
  EXPECT_EQ(d.measure.region_height, 18.0);
  const SceneDef none = BuildText("[scene]\nname = \"x\"\n");
  EXPECT_FALSE(none.measure.fields || none.measure.tube_force || none.measure.mouth_flux);
}

TEST(BedKeys, BedMeasurementsNeedATube) {
  const InputError e = CatchInputError([] { BuildText("[scene]\nmeasurements = [\"tube_force\"]\n"); });
  EXPECT_EQ(e.key(), "scene.measurements");
  EXPECT_TRUE(Contains(e.what(), "need a [tube] section")) << e.what();
}

TEST(BedKeys, PhasesOutOfRangeNamesTheKey) {
  const InputError e = CatchInputError([] { BuildText("[tube]\n[measure]\nphases = 17\n"); });
  EXPECT_EQ(e.key(), "measure.phases");
  EXPECT_EQ(e.line(), 3);
}

TEST(BedKeys, TubeWallsAreTheTubesOwn) {
  const SceneDef d = BuildText("[tube]\nwalls = \"flat\"\nwall_radius = 1.0\nspacing = 2.0\n");
  EXPECT_EQ(d.tube.walls, WallKind::kFlat);
  EXPECT_EQ(d.tube.wall_radius, 1.0);
  EXPECT_EQ(d.tube.spacing, 2.0);
  EXPECT_EQ(d.vessel.wall_radius, 1.5);  // the vessel keeps its own
  const SceneDef defaults = BuildText("[tube]\n");
  EXPECT_EQ(defaults.tube.walls, WallKind::kDiscs);
  EXPECT_EQ(TubeDiscRadius(defaults), defaults.vessel.wall_radius);
  EXPECT_EQ(TubeSpacing(defaults), defaults.vessel.spacing);
  const InputError e = CatchInputError([] { BuildText("[tube]\nwalls = \"none\"\n"); });
  EXPECT_EQ(e.key(), "tube.walls");
}

}  // namespace
}  // namespace vibrobed::scene::testing
