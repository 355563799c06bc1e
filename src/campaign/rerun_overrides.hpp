// `vibrobed rerun --set key=value`: which keys may change freely (run
// control), which change the physics (need --allow-physics-change, and the
// case is marked modified), and which never (the case's identity).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "campaign_plan.hpp"

namespace vibrobed::campaign {

// Keys that change how a case is run, not what it computes (docs/CAMPAIGNS.md):
// run.wall_time_limit_s and run.max_dt_fraction (a refusal threshold; dt itself
// comes from run.dt).
const std::vector<std::string>& RunControlKeys();
bool IsRunControlKey(const std::string& key);

// Checks the overrides against the campaign and stores them in ctx.rerun_set
// (applied to every case of this invocation). Throws scene::InputError naming
// the key for a malformed override, a key or value the scene refuses, an axis
// key or run.seed (the case's identity), or a physics key without
// `allow_physics_change`. Returns true when a physics key is overridden.
bool PrepareRerunOverrides(CampaignContext& ctx, const std::vector<std::string>& overrides,
                           bool allow_physics_change, std::int64_t first_case);

}  // namespace vibrobed::campaign
