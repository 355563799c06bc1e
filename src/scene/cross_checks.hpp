// Private: validation rules that involve more than one key.
#pragma once

#include <optional>
#include <string>

#include "vibrobed/core/scene_def.hpp"

namespace vibrobed::scene::detail {

// Names listed in [scene] that have no SceneDef member of their own.
struct ListedNames {
  bool tube_effect = false;            // "tube" in scene.effects
  bool snapshots_measurement = false;  // "snapshots" in scene.measurements
};

struct KeyProblem {
  std::string key;  // "section.key" to blame
  std::string reason;
};

// The first problem of physical sense or size of a converted scene: steps per
// period and per case, wall sub-particles, flow cells, snapshot data, an
// initial fill below the lattice (input_limits.hpp). Campaigns check every
// axis value with these alone; the other cross-field rules may fail single cases.
std::optional<KeyProblem> FindBoundsProblem(const SceneDef& def);

// The first cross-field problem of a fully converted scene, if any (bounds included).
std::optional<KeyProblem> FindCrossFieldProblem(const SceneDef& def, const ListedNames& listed);

}  // namespace vibrobed::scene::detail
