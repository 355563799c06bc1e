// The tube's own wall keys (tube.walls, tube.wall_radius, tube.spacing):
// independent of the vessel, defaults unchanged (the golden hashes), and the
// smooth (flat) column pushes a grain on its face horizontally only.
#include <gtest/gtest.h>

#include <cmath>

#include "core_test_util.hpp"

namespace vibrobed::testing {
namespace {

int TubeDiscs(const World& world) {
  int n = 0;
  for (std::uint8_t b : world.walls().body) n += b == kTubeBody;
  return n;
}

TEST(TubeWalls, SpacingAndRadiusAreTheTubesOwn) {
  SceneDef s = scenes::Maeno1995();
  const World defaults(s);
  EXPECT_EQ(TubeDiscs(defaults), 2 * (35 + 1));  // Hc 105 at the vessel's spacing 3
  s.tube.spacing = 1.5;
  s.tube.wall_radius = 0.75;
  const World fine(s);
  EXPECT_EQ(TubeDiscs(fine), 2 * (70 + 1));
  EXPECT_EQ(fine.walls().size() - TubeDiscs(fine), defaults.walls().size() - TubeDiscs(defaults));
  EXPECT_DOUBLE_EQ(TubeDiscRadius(s), 0.75);
  s.tube.walls = WallKind::kFlat;
  EXPECT_EQ(TubeDiscs(World(s)), 0);
}

TEST(TubeWalls, FlatColumnFacePushesHorizontallyOnly) {
  SceneDef s = scenes::Bare(1, GrainShape::kDisc);
  s.tube.enabled = true;
  s.tube.walls = WallKind::kFlat;
  World world(s);
  const double column = s.vessel.width / 2 - s.tube.dc / 2, rt = TubeDiscRadius(s), overlap = 0.1;
  // A disc inside the tube touching the left column's inner face, halfway up.
  world.PlaceGrain(0, column + rt + s.grains.disc_radius - overlap, s.tube.hs + 30.0, 0.0, 0.0, 0.0);
  world.Refresh();
  EXPECT_NEAR(world.particles().fx[0], s.contact.k * overlap, 1e-9);
  EXPECT_EQ(world.particles().fz[0], 0.0);
  // Below the column's lower end the rounded end pushes it down and out.
  const double d = rt + s.grains.disc_radius - overlap;
  world.PlaceGrain(0, column + 1.0, s.tube.hs - std::sqrt(d * d - 1.0), 0.0, 0.0, 0.0);
  world.Refresh();
  EXPECT_LT(world.particles().fz[0], 0.0);
  EXPECT_GT(world.particles().fx[0], 0.0);
}

}  // namespace
}  // namespace vibrobed::testing
