// LoadCampaign on small campaigns written to the temp dir.
#include <gtest/gtest.h>

#include <string>

#include "campaign_cases.hpp"
#include "scene_test_util.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::scene::testing {
namespace {

std::string SceneLine() { return "scene = \"" + ShippedScene("maeno1995.toml").string() + "\"\n"; }

CampaignDef LoadText(const std::string& name, const std::string& body) {
  return LoadCampaign(WriteTempFile(name, "[campaign]\n" + SceneLine() + body));
}

TEST(Campaign, ForcedBadDtInAnOverrideLoadsAndFailsOnlyThatCase) {
  const CampaignDef c = LoadText("bad_dt.toml", R"(
[axes]
"drive.gamma" = [5.0, 7.0]
"drive.omega" = [3.0, 4.0]
[[override]]
where = { "drive.gamma" = 7.0, "drive.omega" = 3.0 }
set = { "run.dt" = 0.05 }
)");
  ASSERT_EQ(c.overrides.size(), 1U);
  EXPECT_EQ(c.overrides[0].line, 7);
  ASSERT_EQ(c.overrides[0].where.size(), 2U);
  EXPECT_EQ(c.overrides[0].where[0].first, "drive.gamma");
  EXPECT_EQ(c.overrides[0].where[0].second.number, 7.0);
  ASSERT_EQ(c.overrides[0].set.size(), 1U);
  EXPECT_EQ(c.overrides[0].set[0].key, "run.dt");
  EXPECT_EQ(c.overrides[0].set[0].value.text(), "0.05");
  EXPECT_NO_THROW(BuildCase(c, {0, 0}));
  EXPECT_NO_THROW(BuildCase(c, {0, 1}));
  EXPECT_NO_THROW(BuildCase(c, {1, 1}));
  const InputError e = CatchInputError([&] { BuildCase(c, {1, 0}); });
  EXPECT_EQ(e.key(), "run.dt");
  EXPECT_TRUE(Contains(e.what(), "bad_dt.toml:9 [[override]]")) << e.what();  // the line of the value
}

TEST(Campaign, DefaultsFromTheFileName) {
  const CampaignDef c = LoadText("plain.toml", "");
  EXPECT_EQ(c.name, "plain");
  EXPECT_EQ(c.output, "plain.h5");
  EXPECT_EQ(c.replicas, 1);
  EXPECT_EQ(c.seed, 1U);
  EXPECT_EQ(c.case_wall_time_limit_s, 0.0);
  EXPECT_TRUE(c.axes.empty());
  EXPECT_TRUE(c.set.empty());
  EXPECT_EQ(GridPoints(c).size(), 1U);
}

TEST(Campaign, AxesKeepFileOrder) {
  const CampaignDef c = LoadText("order.toml", R"(
[axes]
"tube.dc" = [30.0, 18.0]
"drive.gamma" = [5.0, 7.0]
"drive.omega" = [3.0]
)");
  ASSERT_EQ(c.axes.size(), 3U);
  EXPECT_EQ(c.axes[0].key, "tube.dc");
  EXPECT_EQ(c.axes[1].key, "drive.gamma");
  EXPECT_EQ(c.axes[2].key, "drive.omega");
  EXPECT_EQ(GridPoints(c).size(), 4U);
}

TEST(Campaign, UnquotedDottedKeysAreSceneKeys) {
  const CampaignDef c = LoadText("dotted.toml", R"(
[set]
run.periods = 100.0
[axes]
drive.gamma = [5, 6]
)");
  ASSERT_EQ(c.set.size(), 1U);
  EXPECT_EQ(c.set[0].key, "run.periods");
  ASSERT_EQ(c.axes.size(), 1U);
  EXPECT_EQ(c.axes[0].key, "drive.gamma");
  EXPECT_EQ(BuildCase(c, {1}).drive.gamma, 6.0);
}

TEST(Campaign, StringAxesUseTheIndexAsNumber) {
  const CampaignDef c = LoadText("strings.toml", "[axes]\n\"run.integrator\" = [\"verlet\", \"gear\"]\n");
  ASSERT_EQ(c.axes.size(), 1U);
  EXPECT_FALSE(c.axes[0].values[1].is_number);
  EXPECT_EQ(c.axes[0].values[1].number, 1.0);
  EXPECT_EQ(BuildCase(c, {1}).run.integrator, Integrator::kGear);
}

TEST(Campaign, WhereMatchesIntegersAgainstFloats) {
  const CampaignDef c = LoadText("where_int.toml", R"(
[axes]
"drive.gamma" = [5.0, 7.0]
[[override]]
where = { "drive.gamma" = 7 }
set = { "run.periods" = 100.0 }
)");
  ASSERT_EQ(c.overrides.size(), 1U);
  EXPECT_EQ(c.overrides[0].where[0].second.toml_text, "7.0");
  EXPECT_EQ(BuildCase(c, {1}).run.periods, 100.0);
  EXPECT_EQ(BuildCase(c, {0}).run.periods, 140.0);
}

TEST(Campaign, AllCampaignKeys) {
  const CampaignDef c =
      LoadCampaign(WriteTempFile("full.toml", "[campaign]\nname = \"full\"\n" + SceneLine() +
                                                  "replicas = 3\nseed = 42\noutput = \"out/full.h5\"\n"
                                                  "case_wall_time_limit_s = 600\n"));
  EXPECT_EQ(c.name, "full");
  EXPECT_EQ(c.replicas, 3);
  EXPECT_EQ(c.seed, 42U);
  EXPECT_EQ(c.output, "out/full.h5");
  EXPECT_EQ(c.case_wall_time_limit_s, 600.0);
  EXPECT_EQ(c.scene_file, ShippedScene("maeno1995.toml"));
  EXPECT_EQ(c.file.filename(), "full.toml");
}

TEST(Campaign, BaseSceneErrorsAreCaughtAtLoad) {
  const InputError e = CatchInputError([] { LoadText("base_bad.toml", "[set]\n\"run.transient_periods\" = 150\n"); });
  EXPECT_EQ(e.key(), "run.transient_periods");
  EXPECT_TRUE(Contains(e.what(), "base_bad.toml:4")) << e.what();
}

TEST(Campaign, SetKeyMayNotAlsoBeAnAxis) {
  const InputError e = CatchInputError(
      [] { LoadText("both.toml", "[set]\n\"drive.gamma\" = 5.0\n[axes]\n\"drive.gamma\" = [5.0, 6.0]\n"); });
  EXPECT_TRUE(Contains(e.what(), "both an axis and in [set]")) << e.what();
}

TEST(Campaign, OverrideMayNotSetAnAxisKey) {
  const InputError e = CatchInputError([] {
    LoadText("set_axis.toml",
             "[axes]\n\"drive.gamma\" = [5.0, 6.0]\n[[override]]\nwhere = { \"drive.gamma\" = 5.0 }\n"
             "set = { \"drive.gamma\" = 5.5 }\n");
  });
  EXPECT_TRUE(Contains(e.what(), "may not set an axis key")) << e.what();
}

TEST(Campaign, SceneRelativeToTheCampaignDirectory) {
  const CampaignDef c = LoadCampaign(SourceDir() / "campaigns" / "quick.toml");
  EXPECT_EQ(c.scene_file, (SourceDir() / "campaigns" / "scenes" / "maeno1995.toml").lexically_normal());
}

TEST(Campaign, MissingCampaignFileSaysCannotOpen) {
  const InputError e = CatchInputError([] { LoadCampaign(SourceDir() / "campaigns" / "nope.toml"); });
  EXPECT_TRUE(Contains(e.what(), "nope.toml")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "cannot open")) << e.what();
}

}  // namespace
}  // namespace vibrobed::scene::testing
