// Scene inheritance (scene.base): a derived scene takes every key of its base
// and overrides some; campaigns store the flattened text.
#include <gtest/gtest.h>

#include "scene_test_util.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::scene {
namespace {
using namespace testing;

constexpr const char* kBase = R"(
[scene]
name = "parent"
effects = ["vibration", "gravity"]
measurements = ["delta_z"]
[grains]
count = 50
[drive]
gamma = 6.0
omega = 4.0
[tube]
dc = 24.0
)";

TEST(BaseScene, DerivedSceneOverridesAndInherits) {
  WriteTempFile("parent.toml", kBase);
  const auto child = WriteTempFile("child.toml", "[scene]\nbase = \"parent.toml\"\nname = \"child\"\n[drive]\nomega = 5.0\n");
  const SceneDef d = LoadScene(child, {});
  EXPECT_EQ(d.name, "child");
  EXPECT_EQ(d.grains.count, 50);
  EXPECT_EQ(d.drive.gamma, 6.0);
  EXPECT_EQ(d.drive.omega, 5.0);
  EXPECT_TRUE(d.tube.enabled);
  EXPECT_EQ(d.tube.dc, 24.0);
}

TEST(BaseScene, ChainsResolveAndCyclesAreRefused) {
  WriteTempFile("parent.toml", kBase);
  WriteTempFile("middle.toml", "[scene]\nbase = \"parent.toml\"\n[grains]\ncount = 60\n");
  const auto leaf = WriteTempFile("leaf.toml", "[scene]\nbase = \"middle.toml\"\n[drive]\ngamma = 7.0\n");
  const SceneDef d = LoadScene(leaf, {});
  EXPECT_EQ(d.grains.count, 60);
  EXPECT_EQ(d.drive.gamma, 7.0);
  EXPECT_EQ(d.drive.omega, 4.0);
  const auto loop = WriteTempFile("loop.toml", "[scene]\nbase = \"loop.toml\"\n");
  const InputError e = CatchInputError([&] { LoadScene(loop, {}); });
  EXPECT_EQ(e.key(), "scene.base");
  EXPECT_TRUE(Contains(e.what(), "levels of base scenes")) << e.what();
}

TEST(BaseScene, MissingBaseNamesTheLine) {
  const auto orphan = WriteTempFile("orphan.toml", "[scene]\nname = \"o\"\nbase = \"nowhere.toml\"\n");
  const InputError e = CatchInputError([&] { LoadScene(orphan, {}); });
  EXPECT_EQ(e.key(), "scene.base");
  EXPECT_EQ(e.line(), 3);
  EXPECT_TRUE(Contains(e.what(), "cannot open scene file")) << e.what();
}

TEST(BaseScene, CampaignStoresTheFlattenedScene) {
  WriteTempFile("parent.toml", kBase);
  WriteTempFile("child.toml", "[scene]\nbase = \"parent.toml\"\n[drive]\nomega = 5.0\n");
  const auto campaign = WriteTempFile("c.toml", "[campaign]\nscene = \"child.toml\"\n[axes]\n\"tube.dc\" = [18.0, 30.0]\n");
  const CampaignDef c = LoadCampaign(campaign);
  EXPECT_EQ(c.scene_text.find("base ="), std::string::npos) << c.scene_text;
  // Replayed from the stored text alone, as resume does.
  const CampaignDef replay = ParseCampaign(c.text, "c.toml", c.scene_text);
  SceneDocument doc = SceneDocument::FromText(replay.scene_text, "stored");
  const SceneDef d = doc.Build();
  EXPECT_EQ(d.drive.omega, 5.0);
  EXPECT_EQ(d.grains.count, 50);
}

}  // namespace
}  // namespace vibrobed::scene
