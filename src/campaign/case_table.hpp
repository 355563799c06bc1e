// A campaign's cases: the Cartesian grid of its axes times the seed replicas,
// each with a stable id and a seed that depends on nothing else.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vibrobed/core/scene_def.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::campaign {

struct PlannedCase {
  std::int64_t case_id = 0;  // row in the archive
  std::int64_t grid_index = 0;
  int replica = 0;
  std::uint64_t seed = 0;        // CaseSeed(campaign seed, CanonicalParams, replica)
  std::vector<int> value_index;  // per axis, index into Axis::values
};

struct CaseTable {
  std::vector<PlannedCase> cases;
  std::vector<std::vector<double>> grid_params;  // [grid point][axis]
};

// The rows an archive already has: each case row's grid point and replica, and
// the axis values of each grid point (grid/params: numbers, or the index in the
// axis list for non-numbers).
struct ExistingRows {
  std::vector<std::vector<double>> grid_params;
  std::vector<std::int64_t> grid_index;
  std::vector<int> replica;
};

// Every case of the campaign. With `existing`, those rows come first, unchanged
// and in their order (the table an archive was planned with, however it grew),
// then the campaign's other cases, new grid points after the old ones. Throws
// std::invalid_argument when an existing row is not a case of the campaign.
CaseTable ExpandCases(const scene::CampaignDef& campaign, const ExistingRows* existing = nullptr);

// The identity of a grid point: "key=value" per axis, sorted by key, one per
// line; numbers in their shortest round-trip form (5 and 5.0 are one value).
std::string CanonicalParams(const scene::CampaignDef& campaign, const std::vector<int>& value_index);

// The case's scene (scene::BuildCaseScene at the case's axis values and seed):
// base scene, the campaign's [set], the axis values, the matching
// [[override]]s, `extra` (rerun --set) and the case seed. Throws scene::InputError.
SceneDef BuildCaseScene(const scene::CampaignDef& campaign, const PlannedCase& planned,
                        const std::vector<std::pair<std::string, std::string>>& extra = {});

}  // namespace vibrobed::campaign
