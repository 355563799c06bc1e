// Campaign files (TOML) -> CampaignDef: a base scene, sweep axes, replicas.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::scene {

struct AxisValue {
  std::string toml_text;  // the value as TOML text: the case identity (CanonicalParams) and messages
  double number = 0.0;    // numeric value, or the index in the list for non-numbers
  bool is_number = true;
  SceneValue value;  // the typed value set on each case's scene
  int line = 0;      // in the campaign file
};

// One scene key set by the campaign file ([set], [[override]] set).
struct SceneSetting {
  std::string key;  // "section.key"
  SceneValue value;
  int line = 0;  // in the campaign file
};

struct Axis {
  std::string key;  // scene key, "section.key"
  std::vector<AxisValue> values;
};

// Extra overrides for the cases whose axis values match `where` exactly.
struct CaseOverride {
  std::vector<std::pair<std::string, AxisValue>> where;  // axis key -> value
  std::vector<SceneSetting> set;
  int line = 0;
};

// Adaptive replicas ([adaptive]): every grid point starts with min_replicas;
// after each round the master adds `batch` replicas to each point whose
// replica sem is above its target, until max_replicas or max_failures.
struct AdaptiveDef {
  bool enabled = false;
  double target_sem_delta_z = 0.0;  // > 0: target for the sem of delta z over replicas
  double target_sem_I = 0.0;        // > 0: also a target for the sem of I; 0: none
  int min_replicas = 8;
  int max_replicas = 32;
  int batch = 4;
  int max_failures = -1;  // failed replicas per grid point that stop it; -1: max(2, max_replicas / 4)
  int line = 0;           // of the [adaptive] table, for messages
};

struct CampaignDef {
  std::string name;
  std::filesystem::path file;        // the campaign file
  std::string text;                  // its full text (stored in the archive)
  std::filesystem::path scene_file;  // base scene, resolved relative to the campaign file
  std::string scene_text;
  // scene_text parsed once per campaign; every case's scene starts from a copy.
  std::shared_ptr<const SceneDocument> base_scene;
  std::vector<SceneSetting> set;  // overrides for every case
  std::vector<Axis> axes;         // grid = Cartesian product, first axis slowest
  std::vector<CaseOverride> overrides;
  int replicas = 1;                   // seed replicas per grid point, >= 1
  bool replicas_given = false;        // campaign.replicas was written (not allowed with [adaptive])
  std::uint64_t seed = 1;             // campaign seed
  // A one-case campaign's seed as given, not derived from `seed` ('vibrobed run
  // --out' stores the --seed its case ran with here, so a rerun reproduces it).
  std::optional<std::uint64_t> case_seed;
  int case_seed_line = 0;
  std::string output;                 // archive path, relative to the working directory
  double case_wall_time_limit_s = 0;  // 0: none
  AdaptiveDef adaptive;               // enabled: rows per grid point are max_replicas
  // Rows per grid point in the archive: replicas, or max_replicas when adaptive.
  int RowsPerGridPoint() const { return adaptive.enabled ? adaptive.max_replicas : replicas; }
};

// Throws InputError naming file, line and key.
CampaignDef LoadCampaign(const std::filesystem::path& file);

// The same from texts already in memory (a campaign stored in an archive):
// the scene is `scene_text`, not read from disk.
CampaignDef ParseCampaign(std::string_view text, std::string_view source_name, std::string_view scene_text);

// One case's scene: the base scene, the campaign's [set], the axis values at
// `value_index` (per axis, into Axis::values), the matching [[override]]s,
// `extra` ("section.key" -> value as text, e.g. rerun --set) and `seed`. The
// typed values are set on a copy of the scene parsed once (base_scene), and
// the seed is stored as it is (all 64 bits). Errors name the campaign file and
// the line of the value. Throws InputError.
SceneDef BuildCaseScene(const CampaignDef& campaign, std::span<const int> value_index, std::uint64_t seed,
                        const std::vector<std::pair<std::string, std::string>>& extra = {});

// vibrobed extend: `grown` may only append axis values and add replicas to the
// campaign an archive was made from. Throws InputError naming grown's file,
// line and key otherwise.
void CheckExtension(const CampaignDef& archived, const CampaignDef& grown);

}  // namespace vibrobed::scene
