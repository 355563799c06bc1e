#include "vibrobed/campaign/axis_text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <exception>

#include "vibrobed/archive/archive.hpp"

namespace vibrobed::campaign {

AxisTexts AxisValueTexts(const scene::CampaignDef& def) {
  AxisTexts texts;
  for (const scene::Axis& axis : def.axes) {
    std::vector<std::string> values;
    bool any_text = false;
    for (const scene::AxisValue& v : axis.values) {
      std::string text = v.is_number ? std::string() : v.toml_text;
      // A string reads without its quotes: tube.walls=flat, as a user writes it in --where.
      if (text.size() >= 2 && text.front() == '\'' && text.back() == '\'') text = text.substr(1, text.size() - 2);
      values.push_back(std::move(text));
      any_text = any_text || !v.is_number;
    }
    if (any_text) texts[axis.key] = std::move(values);
  }
  return texts;
}

AxisTexts ArchiveAxisTexts(const archive::Archive& archive) {
  // Labels only: status must report an archive whose stored campaign no longer parses.
  try {
    const std::string text = archive.ReadString("provenance/campaign_text");
    const std::string scene_text = archive.ReadString("provenance/scene_text");
    return AxisValueTexts(scene::ParseCampaign(text, archive.path() + ":/provenance/campaign_text", scene_text));
  } catch (const std::exception&) {
    return {};
  }
}

std::string AxisValueText(const AxisTexts& texts, const std::string& key, double stored) {
  const auto it = texts.find(key);
  if (it != texts.end() && stored >= 0 && stored == std::floor(stored)) {
    const auto index = static_cast<std::size_t>(stored);
    if (index < it->second.size() && !it->second[index].empty()) return it->second[index];
  }
  return fmt::format("{:g}", stored);
}

}  // namespace vibrobed::campaign
