#include "rerun_overrides.hpp"

#include <algorithm>

#include "case_table.hpp"

namespace vibrobed::campaign {

const std::vector<std::string>& RunControlKeys() {
  static const std::vector<std::string> keys = {"run.wall_time_limit_s", "run.max_dt_fraction"};
  return keys;
}

bool IsRunControlKey(const std::string& key) {
  const auto& keys = RunControlKeys();
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

bool PrepareRerunOverrides(CampaignContext& ctx, const std::vector<std::string>& overrides,
                           bool allow_physics_change, std::int64_t first_case) {
  const std::string origin = "rerun --set";
  bool physics = false;
  ctx.rerun_set.clear();
  for (const std::string& kv : overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw scene::InputError(origin, 0, kv, "--set needs section.key=value");
    const std::string key = kv.substr(0, eq);
    if (key == "run.seed") {
      throw scene::InputError(origin, 0, key, "the seed is the case's identity and cannot be overridden");
    }
    for (const auto& axis : ctx.def.axes) {
      if (axis.key == key) {
        throw scene::InputError(origin, 0, key,
                                "is an axis of the campaign (the case's identity); add axis values with "
                                "'vibrobed extend' instead");
      }
    }
    if (!IsRunControlKey(key)) {
      if (!allow_physics_change) {
        std::string list;
        for (const auto& k : RunControlKeys()) list += (list.empty() ? "" : ", ") + k;
        throw scene::InputError(origin, 0, key,
                                "changes the physics of the case; add --allow-physics-change to rerun it anyway (the "
                                "case is then marked modified), or override only run-control keys (" +
                                    list + ")");
      }
      physics = true;
    }
    ctx.rerun_set.emplace_back(key, kv.substr(eq + 1));
  }
  // Unknown keys and bad values fail here, before anything in the archive changes.
  if (!ctx.rerun_set.empty() && first_case >= 0) {
    BuildCaseScene(ctx.def, ctx.table.cases[static_cast<std::size_t>(first_case)], ctx.rerun_set);
  }
  return physics;
}

}  // namespace vibrobed::campaign
