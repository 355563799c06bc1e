// Test helper: build one case of a campaign the way the campaign runner will.
#pragma once

#include <cstddef>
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

inline SceneDef BuildCase(const CampaignDef& c, const std::vector<std::size_t>& point) {
  SceneDocument doc = SceneDocument::FromText(c.scene_text, c.scene_file.string());
  for (const auto& [key, text] : c.set) doc.Set(key, text, c.file.string());
  for (std::size_t a = 0; a < c.axes.size(); ++a) {
    doc.Set(c.axes[a].key, c.axes[a].values[point[a]].toml_text, c.file.string());
  }
  for (const CaseOverride& o : c.overrides) {
    bool match = true;
    for (const auto& [key, value] : o.where) {
      for (std::size_t a = 0; a < c.axes.size(); ++a) {
        if (c.axes[a].key == key && c.axes[a].values[point[a]].toml_text != value.toml_text) match = false;
      }
    }
    if (!match) continue;
    for (const auto& [key, text] : o.set) doc.Set(key, text, c.file.string() + ":" + std::to_string(o.line));
  }
  return doc.Build();
}

}  // namespace vibrobed::scene::testing
