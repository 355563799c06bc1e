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

// The first cross-field problem of a fully converted scene, if any.
std::optional<KeyProblem> FindCrossFieldProblem(const SceneDef& def, const ListedNames& listed);

}  // namespace vibrobed::scene::detail
