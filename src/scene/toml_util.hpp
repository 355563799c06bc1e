// Private helpers of the scene library around toml++ (never included by public headers).
#pragma once

#include <toml++/toml.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::scene::detail {

// A problem with one value, thrown by the value converters and turned into an
// InputError by a caller that knows the file, key and origin. `at` optionally
// points at the offending node (e.g. one element of an array) for its line.
struct ValueError {
  std::string reason;
  const toml::node* at = nullptr;
};

// One key/value of a table, flattened to a dotted key, in file order.
struct FlatEntry {
  std::string key;
  const toml::node* value = nullptr;
  int line = 0;
};

// 1-based line of a parsed node (0 if it has no source, e.g. built in code).
int LineOf(const toml::node& node);
int LineOf(const toml::key& key);

// The entries of `table` in file order (toml++ iterates tables sorted by key).
std::vector<std::pair<const toml::key*, const toml::node*>> InFileOrder(const toml::table& table);

// Nested tables joined with '.', in file order: `a.b = 1` and `"a.b" = 1` both give "a.b".
std::vector<FlatEntry> Flatten(const toml::table& table);

// "integer", "float", "string", ... for error messages.
std::string_view TypeName(const toml::node& node);

// The value written as TOML text that parses back to the same value.
std::string TomlText(const toml::node& node);

}  // namespace vibrobed::scene::detail

namespace vibrobed::scene {
// What a SceneValue holds: a copy of the parsed node and its TOML text.
struct SceneValue::Impl {
  std::unique_ptr<toml::node> node;
  std::string text;
};
}  // namespace vibrobed::scene

namespace vibrobed::scene::detail {

// A SceneValue of a copy of `node` (a campaign file's value).
SceneValue::Impl MakeSceneValueImpl(const toml::node& node);
SceneValue MakeSceneValue(const toml::node& node);

// Edit distance with adjacent transpositions (optimal string alignment).
int EditDistance(std::string_view a, std::string_view b);

// The candidate nearest to `word` if it is within `max_distance` edits.
std::optional<std::string> Nearest(std::string_view word, std::span<const std::string> candidates,
                                   int max_distance = 2);

// "a, b, c"
std::string JoinNames(std::span<const std::string> names);

// A scene file's text with its `scene.base` chain resolved and flattened
// (scene_base.cpp); the file unchanged when it has no base. Each file of the
// chain is read with the input limits (toml_limits.hpp). Throws InputError.
std::string ReadSceneText(const std::filesystem::path& file);

// Parse TOML text, turning a syntax error into an InputError naming the file and
// line. The text's size, nesting depth and key count are checked first
// (ScanTomlLimits), the length of every key after parsing.
toml::table ParseToml(std::string_view text, const std::string& source_name);

}  // namespace vibrobed::scene::detail
