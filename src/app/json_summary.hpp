// One-line JSON summaries of a case (vibrobed run --json).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vibrobed/core/case_result.hpp"
#include "vibrobed/core/scene_def.hpp"

namespace vibrobed::app {

// `overrides`: the --set arguments ("section.key=value"), echoed under "params".
std::string CaseSummaryJson(const SceneDef& scene, const CaseResult& result,
                            const std::vector<std::string>& overrides = {});

// A JSON number, or null for NaN and infinities (JSON has no spelling for them).
nlohmann::ordered_json JsonNumber(double value);
// Names of the set StationarityFlag bits ("drift", "late_transient", "few_samples").
nlohmann::ordered_json StationarityFlagNames(std::uint32_t flags);

}  // namespace vibrobed::app
