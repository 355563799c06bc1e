// Whether a campaign may grow an archive made from another (vibrobed extend):
// only axis values may be appended and replicas added; every other key must be
// exactly as the archive's campaign has it, so the existing cases stay valid.
#include <fmt/format.h>

#include <algorithm>
#include <map>

#include "toml_util.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::scene {
namespace {

// Keys that may differ between the archive's campaign and the grown one.
bool FreeKey(const std::string& key) {
  return key.rfind("axes.", 0) == 0 || key == "campaign.replicas" || key == "campaign.output";
}

}  // namespace

void CheckExtension(const CampaignDef& archived, const CampaignDef& grown) {
  const std::string file = grown.file.string();
  const toml::table old_root = detail::ParseToml(archived.text, "the archive's campaign");
  const toml::table new_root = detail::ParseToml(grown.text, file);
  if (grown.adaptive.enabled || archived.adaptive.enabled) {
    throw InputError(file, grown.adaptive.enabled ? grown.adaptive.line : 0, "adaptive",
                     "an adaptive campaign grows by its own rounds: extend takes campaigns without [adaptive]");
  }
  std::map<std::string, std::string> old_values;
  for (const detail::FlatEntry& e : detail::Flatten(old_root)) old_values[e.key] = detail::TomlText(*e.value);
  std::map<std::string, bool> seen;
  for (const detail::FlatEntry& e : detail::Flatten(new_root)) {
    seen[e.key] = true;
    if (FreeKey(e.key)) continue;
    const auto it = old_values.find(e.key);
    const std::string value = detail::TomlText(*e.value);
    if (it == old_values.end()) {
      throw InputError(file, e.line, e.key,
                       "not in the archive's campaign: extend may only add axis values and replicas");
    }
    if (it->second != value) {
      throw InputError(file, e.line, e.key,
                       fmt::format("is {} in the archive's campaign, {} here: extend may only add axis values and "
                                   "replicas (a changed key would make the existing cases another campaign's)",
                                   it->second, value));
    }
  }
  for (const auto& [key, value] : old_values) {
    if (!FreeKey(key) && !seen.contains(key)) {
      throw InputError(file, 0, key, fmt::format("is {} in the archive's campaign and missing here", value));
    }
  }
  if (grown.replicas < archived.replicas) {
    throw InputError(file, detail::LineOf(*new_root.at_path("campaign.replicas").node()), "campaign.replicas",
                     fmt::format("{} is fewer than the archive's {}: extend never removes cases", grown.replicas,
                                 archived.replicas));
  }
  if (grown.axes.size() != archived.axes.size()) {
    throw InputError(file, 0, "axes",
                     fmt::format("{} axes here, {} in the archive's campaign: extend keeps the axes and adds values",
                                 grown.axes.size(), archived.axes.size()));
  }
  for (std::size_t a = 0; a < grown.axes.size(); ++a) {
    const Axis& mine = grown.axes[a];
    const Axis& theirs = archived.axes[a];
    const std::string key = "axes." + theirs.key;
    const toml::node* at = new_root.at_path("axes").as_table() ? new_root["axes"].as_table()->get(mine.key) : nullptr;
    const int line = at != nullptr ? detail::LineOf(*at) : 0;
    if (mine.key != theirs.key) {
      throw InputError(file, line, key, fmt::format("axis {} is '{}' here: extend keeps the axes in their order",
                                                    a + 1, mine.key));
    }
    bool prefix = mine.values.size() >= theirs.values.size();
    for (std::size_t k = 0; prefix && k < theirs.values.size(); ++k) {
      const AxisValue& x = mine.values[k];
      const AxisValue& y = theirs.values[k];
      prefix = x.is_number == y.is_number && (x.is_number ? x.number == y.number : x.toml_text == y.toml_text);
    }
    if (!prefix) {
      throw InputError(file, line, key,
                       "must start with the archive's values, in their order: extend appends new values at the end");
    }
  }
}

}  // namespace vibrobed::scene
