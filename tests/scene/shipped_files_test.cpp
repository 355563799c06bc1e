// Every shipped scene and campaign loads, with the values the brief asks for.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "campaign_cases.hpp"
#include "scene_test_util.hpp"
#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::scene::testing {
namespace {

std::vector<std::filesystem::path> TomlFilesIn(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ShippedScenes, AllLoad) {
  const auto files = TomlFilesIn(SourceDir() / "campaigns" / "scenes");
  EXPECT_GE(files.size(), 4U);
  for (const auto& file : files) {
    EXPECT_NO_THROW(LoadScene(file, {})) << file;
  }
}

TEST(ShippedScenes, Maeno1995IsThePapersCase) {
  const SceneDef d = LoadScene(ShippedScene("maeno1995.toml"), {});
  EXPECT_EQ(d.name, "maeno1995");
  EXPECT_EQ(d.grains.count, 200);
  EXPECT_EQ(d.grains.shape, GrainShape::kPoeschel);
  EXPECT_EQ(d.vessel.width, 90.0);
  EXPECT_EQ(d.vessel.height, 135.0);
  EXPECT_EQ(d.drive.gamma, 5.0);
  EXPECT_EQ(d.drive.omega, 3.0);
  EXPECT_TRUE(d.tube.enabled);
  EXPECT_EQ(d.tube.dc, 30.0);
  EXPECT_EQ(d.tube.hs, 45.0);
  EXPECT_EQ(d.tube.hc, 105.0);
  EXPECT_TRUE(d.drive.enabled && d.plate.enabled && d.containment.enabled && d.gravity.enabled && d.internal_damping);
  EXPECT_TRUE(d.measure.delta_z && d.measure.flow && d.measure.monitors);
  EXPECT_FALSE(d.measure.energy);
  // The paper ran 40 periods from a settled bed; the shipped preparation and
  // window are the ones the memory diagnostic chose (docs/STATISTICS.md §4).
  EXPECT_EQ(d.run.periods, 140.0);
  EXPECT_EQ(d.run.transient_periods, 60);
  EXPECT_EQ(d.init.preshake_periods, 20);
  EXPECT_EQ(d.init.preshake_gamma, 7.0);
  EXPECT_EQ(d.init.preshake_omega, 3.0);
  EXPECT_EQ(d.run.torn_strain, 0.9);
  EXPECT_EQ(d.run.dt, 1e-3);
  EXPECT_EQ(d.run.integrator, Integrator::kVerlet);
}

// The control inherits everything from the paper scene (scene.base) and only
// leaves the columns out, keeping the tube's geometry for the delta z window.
TEST(ShippedScenes, NoTubeIsThePaperSceneWithoutColumns) {
  SceneDef with = LoadScene(ShippedScene("maeno1995.toml"), {});
  const SceneDef without = LoadScene(ShippedScene("maeno1995_notube.toml"), {});
  EXPECT_TRUE(without.tube.enabled);
  EXPECT_FALSE(without.tube.columns);
  EXPECT_TRUE(with.tube.columns);
  EXPECT_EQ(without.run.torn_strain, with.run.torn_strain);
  EXPECT_EQ(without.init.preshake_periods, with.init.preshake_periods);
  with.tube.columns = false;
  with.name = without.name;
  ExpectSameDef(with, without);
}

TEST(ShippedScenes, SettleDoesNotVibrate) {
  const SceneDef d = LoadScene(ShippedScene("settle.toml"), {});
  EXPECT_FALSE(d.drive.enabled);
  EXPECT_TRUE(d.plate.enabled && d.containment.enabled && d.gravity.enabled && d.internal_damping);
  EXPECT_EQ(d.run.periods, 5.0);
  EXPECT_TRUE(d.measure.monitors && d.measure.energy);
  EXPECT_FALSE(d.measure.delta_z || d.measure.flow);
}

TEST(ShippedScenes, DiscsIsTheLammpsComparison) {
  const SceneDef d = LoadScene(ShippedScene("discs.toml"), {});
  EXPECT_EQ(d.grains.count, 1000);
  EXPECT_EQ(d.grains.shape, GrainShape::kDisc);
  EXPECT_EQ(d.grains.disc_radius, 3.0);
  EXPECT_EQ(d.grains.sub_mass, 1.0);
  EXPECT_EQ(d.contact.k, 600.0);
  EXPECT_EQ(d.contact.gamma, 2.0);
  EXPECT_EQ(d.vessel.walls, WallKind::kFlat);
  EXPECT_EQ(d.vessel.width, 180.0);
  EXPECT_EQ(d.vessel.height, 400.0);
  EXPECT_EQ(d.drive.gamma, 5.0);
  EXPECT_EQ(d.drive.omega, 3.0);
  EXPECT_EQ(d.drive.ramp_periods, 0.0);
  EXPECT_TRUE(d.drive.enabled && d.gravity.enabled);
  EXPECT_FALSE(d.plate.enabled || d.containment.enabled || d.tube.enabled);
  EXPECT_EQ(d.gravity.g, 9.8);
  EXPECT_EQ(d.run.dt, 0.002);
  EXPECT_EQ(d.run.periods, 30.0);
  EXPECT_EQ(d.run.transient_periods, 10);
  EXPECT_EQ(d.init.lattice_rows, 40);
  EXPECT_EQ(d.init.drag_time, 0.0);
  EXPECT_EQ(d.init.free_settle_time, 0.0);
  EXPECT_FALSE(d.measure.delta_z || d.measure.flow || d.measure.monitors || d.measure.energy);
}

TEST(ShippedScenes, DiscsScaleWithN) {
  const SceneDef d = LoadScene(ShippedScene("discs.toml"), {"grains.count=4000", "vessel.width=720"});
  EXPECT_EQ(d.grains.count, 4000);
  EXPECT_EQ(d.vessel.width, 720.0);
}

TEST(ShippedCampaigns, Maeno1995IsThePapersGrid) {
  const CampaignDef c = LoadCampaign(SourceDir() / "campaigns" / "maeno1995.toml");
  EXPECT_EQ(c.name, "maeno1995");
  ASSERT_TRUE(c.adaptive.enabled);
  EXPECT_EQ(c.adaptive.min_replicas, 8);  // delta z needs an ensemble of >= 8 seeds
  EXPECT_GE(c.adaptive.max_replicas, c.adaptive.min_replicas);
  EXPECT_EQ(c.output, "maeno1995.h5");
  ASSERT_EQ(c.axes.size(), 4U);
  EXPECT_EQ(c.axes[0].key, "drive.gamma");
  EXPECT_EQ(c.axes[1].key, "drive.omega");
  EXPECT_EQ(c.axes[2].key, "tube.dc");
  EXPECT_EQ(c.axes[3].key, "tube.columns");  // the no-tube control is part of the results
  ASSERT_EQ(c.axes[3].values.size(), 2U);
  const std::vector<double> dc = {30.0, 24.0, 18.0};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(c.axes[0].values[i].number, 5.0 + static_cast<double>(i));
    EXPECT_EQ(c.axes[1].values[i].number, 3.0 + static_cast<double>(i));
    EXPECT_EQ(c.axes[2].values[i].number, dc[i]);
  }
  EXPECT_EQ(c.scene_file.filename(), "maeno1995.toml");
  EXPECT_TRUE(std::filesystem::exists(c.scene_file));
  EXPECT_FALSE(c.text.empty());
  EXPECT_FALSE(c.scene_text.empty());
}

// The default job must stay small: about a minute on 2 cores at ~45 million
// sub-particle steps per second per core (docs/PERFORMANCE.md) is ~5e9
// sub-particle steps, pre-shake included.
TEST(ShippedCampaigns, QuickIsSmall) {
  const CampaignDef c = LoadCampaign(SourceDir() / "campaigns" / "quick.toml");
  EXPECT_EQ(c.name, "quick");
  std::vector<std::size_t> index(c.axes.size(), 0);
  double cost = 0.0;
  int cases = 0;
  while (true) {
    for (int r = 0; r < c.RowsPerGridPoint(); ++r) {
      cost += EstimatedCaseCost(BuildCase(c, index));
      ++cases;
    }
    std::size_t a = 0;
    while (a < index.size() && ++index[a] == c.axes[a].values.size()) index[a++] = 0;
    if (a == index.size()) break;
  }
  EXPECT_GE(cases, 8);  // enough points for every figure to have something to show
  EXPECT_LE(cases, 32);
  EXPECT_LT(cost, 5.5e9) << cases << " cases";
}

// Every campaign file shipped in campaigns/ loads, and every grid point of it
// builds a valid scene (ranges, the stability limit of run.dt and of the
// settling step, cross-field rules).
TEST(ShippedCampaigns, EveryCaseBuilds) {
  const auto files = TomlFilesIn(SourceDir() / "campaigns");
  EXPECT_GE(files.size(), 8U);
  for (const auto& file : files) {
    try {
      const CampaignDef c = LoadCampaign(file);
      for (const auto& point : GridPoints(c)) {
        EXPECT_NO_THROW(BuildCase(c, point)) << file;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << file << ": " << e.what();
    }
  }
}

// The typed path (values on the scene parsed once) gives bit for bit the
// definition of the text path it replaced, for every case of the shipped
// campaigns and of one with [set], string axes and an [[override]].
TEST(ShippedCampaigns, TypedCaseScenesEqualTheTextPath) {
  std::vector<CampaignDef> campaigns;
  for (const char* name : {"maeno1995.toml", "quick.toml", "regression.toml"}) {
    campaigns.push_back(LoadCampaign(SourceDir() / "campaigns" / name));
  }
  campaigns.push_back(
      LoadCampaign(WriteTempFile("typed.toml", "[campaign]\nscene = \"" + ShippedScene("maeno1995.toml").string() + R"("
seed = 9
[set]
"run.periods" = 100
"init.fill_height" = 61.5
[axes]
"drive.gamma" = [5, 6.25, 1e1]
"run.integrator" = ["verlet", "gear"]
[[override]]
where = { "run.integrator" = "gear", "drive.gamma" = 6.25 }
set = { "run.dt" = 0.0001, "scene.name" = "gear case" }
)")));
  int cases = 0;
  for (const CampaignDef& c : campaigns) {
    std::uint64_t seed = 0x123456789abcdefULL;
    for (const auto& point : GridPoints(c)) {
      seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
      const std::uint64_t seed63 = seed >> 1;  // what the text path can carry
      SCOPED_TRACE(c.file.string() + " case " + std::to_string(cases));
      ExpectSameDef(BuildCase(c, point, seed63), TextPathCase(c, point, seed63));
      ++cases;
    }
  }
  EXPECT_GE(cases, 40);
}

// The seed is stored as it is: all 64 bits, which the text path (a TOML
// integer) could not carry.
TEST(ShippedCampaigns, CaseSeedsKeepAll64Bits) {
  const CampaignDef c = LoadCampaign(SourceDir() / "campaigns" / "quick.toml");
  const std::vector<std::size_t> first(c.axes.size(), 0);
  EXPECT_EQ(BuildCase(c, first, 0xfedcba9876543210ULL).run.seed, 0xfedcba9876543210ULL);
  EXPECT_THROW(TextPathCase(c, first, 0xfedcba9876543210ULL), InputError);
}

}  // namespace
}  // namespace vibrobed::scene::testing
