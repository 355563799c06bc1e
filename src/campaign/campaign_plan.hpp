// A campaign planned before anything runs: its cases, the expected cost of
// each (the scheduler runs the longest first), the archive's layout and the
// per-case plan rows. Every rank plans alike from the same campaign text.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "case_table.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::campaign {

// Everything a rank needs to run cases of a campaign.
struct CampaignContext {
  scene::CampaignDef def;
  CaseTable table;
  std::vector<double> cost;  // expected cost per case (0 for cases whose scene fails to build)
  archive::Layout layout;
  std::vector<archive::CasePlan> plans;
  // rerun --set: overrides applied to every case this invocation runs.
  std::vector<std::pair<std::string, std::string>> rerun_set;
};

// `existing`: the rows of an archive planned earlier (resume, rerun, extend),
// kept in their order; see ExpandCases.
CampaignContext PlanCampaign(const scene::CampaignDef& def, const ExistingRows* existing = nullptr);

// About how large an archive of this layout grows, with a 10% margin.
std::uintmax_t EstimatedArchiveBytes(const archive::Layout& l);

// "" when `path`'s directory exists, is writable and has `bytes_needed` free;
// otherwise the one-line reason.
std::string CheckWritableTarget(const std::string& path, std::uintmax_t bytes_needed);

}  // namespace vibrobed::campaign
