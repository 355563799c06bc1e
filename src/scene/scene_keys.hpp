// Private: the table of scene keys ("section.key") and their per-value checks.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "toml_util.hpp"
#include "vibrobed/core/scene_def.hpp"

namespace vibrobed::scene::detail {

// Known sections in documentation order, and every "section.key".
std::span<const std::string> SectionNames();
std::span<const std::string> DottedKeys();

bool IsSection(std::string_view section);
bool IsKey(std::string_view section, std::string_view key);

// Reasons for unknown names, with "did you mean ...?" when one is close.
std::string UnknownSectionReason(std::string_view section);
std::string UnknownKeyReason(std::string_view dotted_key);

// Convert `value`, check its type and range on its own, and store it in `def`.
// The key must be known. Throws ValueError.
void ApplyValue(SceneDef& def, std::string_view section, std::string_view key, const toml::node& value);

// Check a "section.key" override on its own (known key, type, range), without a
// scene: nullopt if acceptable.
std::optional<ValueError> CheckValue(std::string_view dotted_key, const toml::node& value);

// Why a name or path cannot be used (too long, or a control character), or nullopt.
std::optional<std::string> NameProblem(std::string_view s, std::size_t max_length);

// Effect and measurement names accepted in [scene] effects / measurements.
inline constexpr std::string_view kTubeEffect = "tube";
inline constexpr std::string_view kSnapshotsMeasurement = "snapshots";

}  // namespace vibrobed::scene::detail
