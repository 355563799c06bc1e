// The parser entry points the fuzzers drive, shared by the libFuzzer targets
// and the regression test that replays the kept corpus in the normal build.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "vibrobed/scene/campaign_file.hpp"
#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::fuzz {

// A scene file's text, then the last line taken as a --set override.
// Returns true when the input was accepted; bad input must only ever throw InputError.
inline bool FuzzScene(std::string_view text) {
  try {
    scene::SceneDocument doc = scene::SceneDocument::FromText(text, "fuzz.toml");
    const auto newline = text.rfind('\n');
    const std::string_view last = newline == std::string_view::npos ? text : text.substr(newline + 1);
    const auto eq = last.find('=');
    if (eq != std::string_view::npos) doc.Set(last.substr(0, eq), last.substr(eq + 1), "--set");
    (void)doc.Build();
    return true;
  } catch (const scene::InputError&) {
    return false;
  }
}

// A campaign file's text against a fixed, valid base scene.
inline bool FuzzCampaign(std::string_view text) {
  static const std::string kScene =
      "[scene]\nname = \"fuzz\"\n[grains]\ncount = 50\n[tube]\ndc = 24\n[run]\nperiods = 4.0\ntransient_periods = 1\n";
  try {
    (void)scene::ParseCampaign(text, "fuzz-campaign.toml", kScene);
    return true;
  } catch (const scene::InputError&) {
    return false;
  }
}

}  // namespace vibrobed::fuzz
