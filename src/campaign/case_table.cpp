#include "case_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <string>

#include "vibrobed/core/random.hpp"

namespace vibrobed::campaign {

std::string CanonicalParams(const scene::CampaignDef& campaign, const std::vector<int>& value_index) {
  std::vector<std::string> lines;
  for (std::size_t a = 0; a < campaign.axes.size(); ++a) {
    const scene::AxisValue& v = campaign.axes[a].values[static_cast<std::size_t>(value_index[a])];
    lines.push_back(campaign.axes[a].key + "=" + (v.is_number ? fmt::format("{}", v.number) : v.toml_text));
  }
  std::sort(lines.begin(), lines.end());
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

CaseTable ExpandCases(const scene::CampaignDef& campaign) {
  CaseTable table;
  std::int64_t grid_points = 1;
  for (const auto& axis : campaign.axes) grid_points *= static_cast<std::int64_t>(axis.values.size());
  std::vector<int> index(campaign.axes.size(), 0);
  // A campaign of one case per grid point with run.seed in [set] (what 'vibrobed
  // run --out' stores) runs with that seed, not one derived from it: the archive
  // then reproduces the --seed the case was run with.
  std::optional<std::uint64_t> fixed_seed;
  if (campaign.RowsPerGridPoint() == 1) {
    for (const auto& [key, value] : campaign.set) {
      if (key == "run.seed") {
        try {
          fixed_seed = std::stoull(value);
        } catch (const std::exception&) {
        }
      }
    }
  }
  for (std::int64_t g = 0; g < grid_points; ++g) {
    // First axis slowest: decompose g in mixed radix from the last axis.
    std::int64_t rest = g;
    for (std::size_t a = campaign.axes.size(); a-- > 0;) {
      const auto n = static_cast<std::int64_t>(campaign.axes[a].values.size());
      index[a] = static_cast<int>(rest % n);
      rest /= n;
    }
    std::vector<double> params;
    for (std::size_t a = 0; a < campaign.axes.size(); ++a) params.push_back(campaign.axes[a].values[index[a]].number);
    table.grid_params.push_back(params);
    const std::string identity = CanonicalParams(campaign, index);
    for (int r = 0; r < campaign.RowsPerGridPoint(); ++r) {
      PlannedCase c;
      c.case_id = g * campaign.RowsPerGridPoint() + r;
      c.grid_index = g;
      c.replica = r;
      c.seed = fixed_seed ? *fixed_seed : CaseSeed(campaign.seed, identity, r);
      c.value_index = index;
      table.cases.push_back(c);
    }
  }
  return table;
}

namespace {
bool OverrideMatches(const scene::CampaignDef& campaign, const scene::CaseOverride& o, const PlannedCase& c) {
  for (const auto& [key, value] : o.where) {
    for (std::size_t a = 0; a < campaign.axes.size(); ++a) {
      if (campaign.axes[a].key != key) continue;
      const scene::AxisValue& mine = campaign.axes[a].values[c.value_index[a]];
      if (mine.is_number != value.is_number) return false;
      if (mine.is_number ? mine.number != value.number : mine.toml_text != value.toml_text) return false;
    }
  }
  return true;
}
}  // namespace

SceneDef BuildCaseScene(const scene::CampaignDef& campaign, const PlannedCase& planned) {
  scene::SceneDocument doc = scene::SceneDocument::FromText(campaign.scene_text, campaign.scene_file.string());
  const std::string origin = campaign.file.string();
  for (const auto& [key, value] : campaign.set) doc.Set(key, value, origin + " [set]");
  for (std::size_t a = 0; a < campaign.axes.size(); ++a) {
    doc.Set(campaign.axes[a].key, campaign.axes[a].values[planned.value_index[a]].toml_text, origin + " [axes]");
  }
  for (const auto& o : campaign.overrides) {
    if (!OverrideMatches(campaign, o, planned)) continue;
    for (const auto& [key, value] : o.set) doc.Set(key, value, origin + ":" + std::to_string(o.line) + " [[override]]");
  }
  doc.Set("run.seed", std::to_string(planned.seed), "case seed");
  return doc.Build();
}

}  // namespace vibrobed::campaign
