// Campaign files (TOML) -> CampaignDef: a base scene, sweep axes, replicas.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::scene {

struct AxisValue {
  std::string toml_text;  // the value as TOML text, fed to SceneDocument::Set
  double number = 0.0;    // numeric value, or the index in the list for non-numbers
  bool is_number = true;
};

struct Axis {
  std::string key;  // scene key, "section.key"
  std::vector<AxisValue> values;
};

// Extra overrides for the cases whose axis values match `where` exactly.
struct CaseOverride {
  std::vector<std::pair<std::string, AxisValue>> where;  // axis key -> value
  std::vector<std::pair<std::string, std::string>> set;  // scene key -> TOML text
  int line = 0;
};

struct CampaignDef {
  std::string name;
  std::filesystem::path file;        // the campaign file
  std::string text;                  // its full text (stored in the archive)
  std::filesystem::path scene_file;  // base scene, resolved relative to the campaign file
  std::string scene_text;
  std::vector<std::pair<std::string, std::string>> set;  // overrides for every case
  std::vector<Axis> axes;                                // grid = Cartesian product, first axis slowest
  std::vector<CaseOverride> overrides;
  int replicas = 1;                   // seed replicas per grid point, >= 1
  std::uint64_t seed = 1;             // campaign seed
  std::string output;                 // archive path, relative to the working directory
  double case_wall_time_limit_s = 0;  // 0: none
};

// Throws InputError naming file, line and key.
CampaignDef LoadCampaign(const std::filesystem::path& file);

// The same from texts already in memory (a campaign stored in an archive):
// the scene is `scene_text`, not read from disk.
CampaignDef ParseCampaign(std::string_view text, std::string_view source_name, std::string_view scene_text);

}  // namespace vibrobed::scene
