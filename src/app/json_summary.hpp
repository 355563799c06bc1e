// One-line JSON summaries of a case (vibrobed run --json).
#pragma once

#include <string>
#include <vector>

#include "vibrobed/core/case_result.hpp"
#include "vibrobed/core/scene_def.hpp"

namespace vibrobed::app {

// `overrides`: the --set arguments ("section.key=value"), echoed under "params".
std::string CaseSummaryJson(const SceneDef& scene, const CaseResult& result,
                            const std::vector<std::string>& overrides = {});

// A JSON number, or null for NaN and infinities.
std::string JsonNumber(double value);
std::string JsonString(const std::string& text);

}  // namespace vibrobed::app
