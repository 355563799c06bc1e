// Runs one case end to end: initial state, vibration, the named measurements.
// Serial; knows nothing of MPI or files.
#pragma once

#include <functional>
#include <string_view>

#include "vibrobed/core/case_result.hpp"
#include "vibrobed/core/scene_def.hpp"

namespace vibrobed {

struct CaseHooks {
  // Called now and then with the stage ("settle" or "run") and its completed fraction.
  std::function<void(std::string_view stage, double fraction)> progress;
  // Polled once per period (every few thousand steps while settling); true
  // ends the case early with status pending.
  std::function<bool()> stop_requested;
};

// Never throws for numerical trouble: a blow-up, an impossible initial state or
// the wall-time limit gives status kFailed with the reason and the step.
CaseResult RunCase(const SceneDef& scene, const CaseHooks& hooks = {});

// Relative cost estimate (sub-particle steps), for longest-first scheduling.
double EstimatedCaseCost(const SceneDef& scene);

}  // namespace vibrobed
