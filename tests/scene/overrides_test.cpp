// SceneDocument::Set and LoadScene's "section.key=value" overrides.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scene_test_util.hpp"

namespace vibrobed::scene::testing {
namespace {

constexpr const char* kSceneWithTube = "[drive]\nomega = 3.0\n[tube]\ndc = 30.0\n";

TEST(SceneSet, ReplacesAValue) {
  SceneDocument doc = SceneDocument::FromText(kSceneWithTube, "a.toml");
  doc.Set("drive.omega", "4.5", "--set");
  doc.Set("tube.dc", "24", "--set");
  const SceneDef def = doc.Build();
  EXPECT_EQ(def.drive.omega, 4.5);
  EXPECT_EQ(def.tube.dc, 24.0);
}

TEST(SceneSet, CreatesAnAbsentSectionSoTubeTurnsOn) {
  SceneDocument doc = SceneDocument::FromText("[drive]\nomega = 3.0\n", "a.toml");
  EXPECT_FALSE(doc.Build().tube.enabled);
  doc.Set("tube.dc", "24", "--set");
  const SceneDef def = doc.Build();
  EXPECT_TRUE(def.tube.enabled);
  EXPECT_EQ(def.tube.dc, 24.0);
  EXPECT_EQ(def.tube.hs, TubeDef{}.hs);
  EXPECT_EQ(def.tube.hc, TubeDef{}.hc);
}

TEST(SceneSet, AcceptsQuotedAndBareStrings) {
  SceneDocument doc = SceneDocument::FromText("", "a.toml");
  doc.Set("run.integrator", "gear", "--set");
  EXPECT_EQ(doc.Build().run.integrator, Integrator::kGear);
  doc.Set("run.integrator", "\"verlet\"", "--set");
  EXPECT_EQ(doc.Build().run.integrator, Integrator::kVerlet);
  doc.Set("scene.name", "my run", "--set");
  EXPECT_EQ(doc.Build().name, "my run");
  doc.Set("scene.name", "2024", "--set");  // a string key takes the text as written
  EXPECT_EQ(doc.Build().name, "2024");
}

TEST(SceneSet, AcceptsArrays) {
  SceneDocument doc = SceneDocument::FromText("", "a.toml");
  doc.Set("scene.effects", "[\"gravity\", \"vibration\"]", "--set");
  doc.Set("measure.snapshot_phases", "[0.0, 0.5]", "--set");
  const SceneDef def = doc.Build();
  EXPECT_TRUE(def.gravity.enabled && def.drive.enabled);
  EXPECT_FALSE(def.plate.enabled || def.containment.enabled || def.internal_damping);
  EXPECT_EQ(def.measure.snapshot_phases, (std::vector<double>{0.0, 0.5}));
}

TEST(SceneSet, UnknownKeyNamesOriginAndSuggests) {
  SceneDocument doc = SceneDocument::FromText("", "a.toml");
  const InputError e = CatchInputError([&] { doc.Set("drive.omgea", "4", "campaign.toml:12"); });
  EXPECT_EQ(e.line(), 0);
  EXPECT_EQ(e.key(), "drive.omgea");
  EXPECT_TRUE(Contains(e.what(), "did you mean 'drive.omega'?")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "campaign.toml:12")) << e.what();
}

TEST(SceneSet, KeyWithoutSectionIsAnError) {
  SceneDocument doc = SceneDocument::FromText("", "a.toml");
  const InputError e = CatchInputError([&] { doc.Set("omega", "4", "--set"); });
  EXPECT_TRUE(Contains(e.what(), "'drive.omega'")) << e.what();
}

TEST(SceneSet, WrongTypeIsAnErrorAtSetTime) {
  SceneDocument doc = SceneDocument::FromText("", "a.toml");
  const InputError string_for_float = CatchInputError([&] { doc.Set("drive.gamma", "fast", "--set"); });
  EXPECT_TRUE(Contains(string_for_float.what(), "expected a number")) << string_for_float.what();
  EXPECT_TRUE(Contains(string_for_float.what(), "(from --set)")) << string_for_float.what();
  const InputError float_for_int = CatchInputError([&] { doc.Set("grains.count", "100.0", "--set"); });
  EXPECT_TRUE(Contains(float_for_int.what(), "expected an integer")) << float_for_int.what();
}

TEST(SceneSet, CrossFieldErrorOfAnOverrideNamesTheOrigin) {
  SceneDocument doc = SceneDocument::FromText("[run]\ndt = 1e-3\n", "a.toml");
  doc.Set("run.dt", "0.05", "--set");
  const InputError e = CatchInputError([&] { doc.Build(); });
  EXPECT_EQ(e.line(), 0);
  EXPECT_EQ(e.key(), "run.dt");
  EXPECT_TRUE(Contains(e.what(), "(from --set)")) << e.what();
  EXPECT_EQ(std::string(e.what()).rfind("a.toml: key 'run.dt': ", 0), 0U) << e.what();
}

TEST(SceneSet, CopiesAreIndependent) {
  const SceneDocument base = SceneDocument::FromText(kSceneWithTube, "a.toml");
  SceneDocument copy = base;
  copy.Set("drive.omega", "5", "--set");
  EXPECT_EQ(base.Build().drive.omega, 3.0);
  EXPECT_EQ(copy.Build().drive.omega, 5.0);
  SceneDocument assigned = SceneDocument::FromText("", "b.toml");
  assigned = copy;
  EXPECT_EQ(assigned.Build().drive.omega, 5.0);
  EXPECT_EQ(assigned.source_name(), "a.toml");
}

TEST(SceneSet, FileLinesSurviveACopy) {
  SceneDocument copy = SceneDocument::FromText("[drive]\nomega = 3.0\n\n[grains]\ncount = 0\n", "a.toml");
  copy.Set("drive.omega", "4", "--set");
  const InputError e = CatchInputError([&] { copy.Build(); });
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(e.key(), "grains.count");
}

TEST(LoadScene, AppliesOverrides) {
  const SceneDef def =
      LoadScene(ShippedScene("maeno1995_notube.toml"), {"tube.dc=24", "drive.gamma = 7", "run.integrator=gear"});
  EXPECT_TRUE(def.tube.enabled);
  EXPECT_EQ(def.tube.dc, 24.0);
  EXPECT_EQ(def.drive.gamma, 7.0);
  EXPECT_EQ(def.run.integrator, Integrator::kGear);
}

TEST(LoadScene, MalformedOverrideIsAnError) {
  const InputError e = CatchInputError([] { LoadScene(ShippedScene("maeno1995.toml"), {"run.periods"}); });
  EXPECT_TRUE(Contains(e.what(), "--set")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "run.periods")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "section.key=value")) << e.what();
}

TEST(LoadScene, UnknownOverrideKeyNamesTheOrigin) {
  const InputError e = CatchInputError([] { LoadScene(ShippedScene("maeno1995.toml"), {"drive.omgea=4"}); });
  EXPECT_TRUE(Contains(e.what(), "(from --set)")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "did you mean 'drive.omega'?")) << e.what();
}

}  // namespace
}  // namespace vibrobed::scene::testing
