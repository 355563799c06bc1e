// Test helper: build one case of a campaign the way the campaign runner will.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::scene::testing {

// Axis value indices of every grid point, first axis slowest.
inline std::vector<std::vector<std::size_t>> GridPoints(const CampaignDef& c) {
  std::vector<std::vector<std::size_t>> points{{}};
  for (const Axis& axis : c.axes) {
    std::vector<std::vector<std::size_t>> next;
    for (const auto& point : points) {
      for (std::size_t i = 0; i < axis.values.size(); ++i) {
        next.push_back(point);
        next.back().push_back(i);
      }
    }
    points = std::move(next);
  }
  return points;
}

inline std::vector<int> ValueIndex(const std::vector<std::size_t>& point) {
  return std::vector<int>(point.begin(), point.end());
}

// The production path: typed values on the base scene parsed once.
inline SceneDef BuildCase(const CampaignDef& c, const std::vector<std::size_t>& point, std::uint64_t seed = 1) {
  return BuildCaseScene(c, ValueIndex(point), seed);
}

// The path the campaign runner took before the typed one (kept as the
// reference the typed path must reproduce bit for bit): the base scene parsed
// again from its text, every value written back as TOML text and parsed, the
// seed too (which limited it to 63 bits).
inline SceneDef TextPathCase(const CampaignDef& c, const std::vector<std::size_t>& point, std::uint64_t seed) {
  SceneDocument doc = SceneDocument::FromText(c.scene_text, c.scene_file.string());
  for (const SceneSetting& s : c.set) doc.Set(s.key, s.value.text(), c.file.string());
  for (std::size_t a = 0; a < c.axes.size(); ++a) {
    doc.Set(c.axes[a].key, c.axes[a].values[point[a]].toml_text, c.file.string());
  }
  for (const CaseOverride& o : c.overrides) {
    bool match = true;
    for (const auto& [key, value] : o.where) {
      for (std::size_t a = 0; a < c.axes.size(); ++a) {
        const AxisValue& mine = c.axes[a].values[point[a]];
        if (c.axes[a].key != key) continue;
        if (mine.is_number != value.is_number ||
            (mine.is_number ? mine.number != value.number : mine.toml_text != value.toml_text)) {
          match = false;
        }
      }
    }
    if (!match) continue;
    for (const SceneSetting& s : o.set) doc.Set(s.key, s.value.text(), c.file.string());
  }
  doc.Set("run.seed", std::to_string(seed), "case seed");
  return doc.Build();
}

}  // namespace vibrobed::scene::testing
