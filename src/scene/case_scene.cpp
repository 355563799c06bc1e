// One case of a campaign: typed values on a copy of the base scene parsed once
// per campaign. Nothing is written back to TOML text and parsed again, so a
// case costs a tree copy and the conversion, and the seed keeps all 64 bits.
#include <fmt/format.h>

#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::scene {
namespace {

bool SameAxisValue(const AxisValue& a, const AxisValue& b) {
  if (a.is_number != b.is_number) return false;
  return a.is_number ? a.number == b.number : a.toml_text == b.toml_text;
}

bool OverrideMatches(const CampaignDef& campaign, const CaseOverride& o, std::span<const int> value_index) {
  for (const auto& [key, wanted] : o.where) {
    for (std::size_t a = 0; a < campaign.axes.size(); ++a) {
      if (campaign.axes[a].key != key) continue;
      if (!SameAxisValue(campaign.axes[a].values[static_cast<std::size_t>(value_index[a])], wanted)) return false;
    }
  }
  return true;
}

}  // namespace

SceneDef BuildCaseScene(const CampaignDef& campaign, std::span<const int> value_index, std::uint64_t seed,
                        const std::vector<std::pair<std::string, std::string>>& extra) {
  if (campaign.base_scene == nullptr || value_index.size() != campaign.axes.size()) {
    throw InputError(campaign.file.string(), 0, "", "internal error: a case of a campaign that was not parsed");
  }
  SceneDocument doc = *campaign.base_scene;
  const std::string file = campaign.file.string();
  for (const SceneSetting& s : campaign.set) doc.Set(s.key, s.value, fmt::format("{}:{} [set]", file, s.line));
  for (std::size_t a = 0; a < campaign.axes.size(); ++a) {
    const AxisValue& v = campaign.axes[a].values[static_cast<std::size_t>(value_index[a])];
    doc.Set(campaign.axes[a].key, v.value, fmt::format("{}:{} [axes]", file, v.line));
  }
  for (const CaseOverride& o : campaign.overrides) {
    if (!OverrideMatches(campaign, o, value_index)) continue;
    for (const SceneSetting& s : o.set) doc.Set(s.key, s.value, fmt::format("{}:{} [[override]]", file, s.line));
  }
  for (const auto& [key, value] : extra) doc.Set(key, value, "rerun --set");
  SceneDef def = doc.Build();
  // After Build: no check reads the seed, and a TOML integer could not hold
  // seeds of 2^63 and more.
  def.run.seed = seed;
  return def;
}

}  // namespace vibrobed::scene
