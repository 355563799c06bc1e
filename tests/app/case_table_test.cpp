// Stable case identity: a case's seed follows from the campaign seed, its
// parameter values and its replica only, so a campaign can grow.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <tuple>

#include "case_table.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::campaign {
namespace {

constexpr const char* kScene = R"(
[scene]
name = "t"
effects = ["vibration", "gravity"]
measurements = ["delta_z"]
[grains]
count = 10
)";

scene::CampaignDef Campaign(const std::string& axes, int replicas) {
  const std::string text = "[campaign]\nname = \"c\"\nscene = \"s.toml\"\nreplicas = " + std::to_string(replicas) +
                           "\nseed = 42\n[axes]\n" + axes;
  return scene::ParseCampaign(text, "c.toml", kScene);
}

std::map<std::tuple<double, double, int>, std::uint64_t> Seeds(const scene::CampaignDef& c) {
  std::map<std::tuple<double, double, int>, std::uint64_t> seeds;
  const CaseTable t = ExpandCases(c);
  for (const PlannedCase& pc : t.cases) {
    const auto& p = t.grid_params[static_cast<std::size_t>(pc.grid_index)];
    seeds[{p[0], p[1], pc.replica}] = pc.seed;
  }
  return seeds;
}

TEST(CaseIdentity, GrowingACampaignKeepsEveryExistingSeed) {
  const auto small = Seeds(Campaign("\"drive.gamma\" = [5.0, 7.0]\n\"drive.omega\" = [3.0]\n", 2));
  const auto grown = Seeds(Campaign("\"drive.gamma\" = [5.0, 6.0, 7.0]\n\"drive.omega\" = [3.0, 5.0]\n", 4));
  ASSERT_EQ(small.size(), 4u);
  ASSERT_EQ(grown.size(), 24u);
  for (const auto& [key, seed] : small) EXPECT_EQ(grown.at(key), seed);
}

TEST(CaseIdentity, AxisOrderAndNumberSpellingDoNotMatter) {
  const auto a = Seeds(Campaign("\"drive.gamma\" = [5.0, 7.0]\n\"drive.omega\" = [3.0]\n", 2));
  const auto b = Seeds(Campaign("\"drive.omega\" = [3]\n\"drive.gamma\" = [7, 5]\n", 2));
  for (const auto& [key, seed] : a) {
    EXPECT_EQ(b.at({std::get<1>(key), std::get<0>(key), std::get<2>(key)}), seed);
  }
}

TEST(CaseIdentity, SeedsDifferAcrossCasesAndAre63Bits) {
  const auto seeds = Seeds(Campaign("\"drive.gamma\" = [5.0, 6.0, 7.0]\n\"drive.omega\" = [3.0, 4.0, 5.0]\n", 8));
  std::map<std::uint64_t, int> seen;
  for (const auto& [key, seed] : seeds) {
    EXPECT_LT(seed, 1ULL << 63);
    EXPECT_EQ(seen[seed]++, 0) << "seed repeated";
  }
}

TEST(CaseIdentity, CanonicalParamsAreSortedShortestNumbers) {
  const scene::CampaignDef c = Campaign("\"drive.omega\" = [3.0]\n\"drive.gamma\" = [5.50]\n", 1);
  EXPECT_EQ(CanonicalParams(c, {0, 0}), "drive.gamma=5.5\ndrive.omega=3\n");
}

}  // namespace
}  // namespace vibrobed::campaign
