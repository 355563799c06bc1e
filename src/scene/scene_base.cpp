// Scene inheritance: `[scene] base = "other.toml"` takes every key of the base
// scene and lets this file override or add keys, so settings that a family of
// scenes shares (the paper's bed, contact law, preparation) live in one file.
// The result is flattened to one TOML text, so campaigns store and replay it
// without the base file.
#include <fmt/format.h>

#include <sstream>

#include "toml_limits.hpp"
#include "toml_util.hpp"
#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::scene::detail {
namespace {

constexpr int kMaxBaseDepth = 8;

std::string Resolve(const std::filesystem::path& file, int depth) {
  FileText read = ReadInputFile(file);
  if (!read.text) throw InputError(file.string(), 0, "", "cannot open scene file: " + read.problem);
  std::optional<std::string>& text = read.text;
  toml::table derived = ParseToml(*text, file.string());
  const toml::node* base = derived.at_path("scene.base").node();
  if (base == nullptr) return *text;  // the common case: the file as it is, lines intact
  const auto* name = base->as_string();
  if (name == nullptr || name->get().empty()) {
    throw InputError(file.string(), LineOf(*base), "scene.base", "expected the path of a scene file (a string)");
  }
  if (depth >= kMaxBaseDepth) {
    throw InputError(file.string(), LineOf(*base), "scene.base",
                     fmt::format("more than {} levels of base scenes (a cycle?)", kMaxBaseDepth));
  }
  const std::filesystem::path base_path = file.parent_path() / name->get();
  std::string base_text;
  try {
    base_text = Resolve(base_path, depth + 1);
  } catch (const InputError& e) {
    throw InputError(file.string(), LineOf(*base), "scene.base", fmt::format("in base scene: {}", e.what()));
  }
  toml::table merged = ParseToml(base_text, base_path.string());
  // Every leaf of this file replaces (or adds to) the base; tables merge.
  for (const FlatEntry& e : Flatten(derived)) {
    if (e.key == "scene.base") continue;
    const std::size_t dot = e.key.find('.');
    if (dot == std::string::npos) {
      throw InputError(file.string(), e.line, e.key, "a scene key belongs to a section ([section] key = value)");
    }
    const std::string section = e.key.substr(0, dot);
    toml::table* target = merged[section].as_table();
    if (target == nullptr) {
      merged.insert_or_assign(section, toml::table{});
      target = merged[section].as_table();
    }
    std::unique_ptr<toml::node> copy;
    e.value->visit([&](const auto& v) { copy = std::make_unique<std::decay_t<decltype(v)>>(v); });
    target->insert_or_assign(e.key.substr(dot + 1), std::move(*copy));
  }
  std::ostringstream out;
  out << "# " << file.filename().string() << " over its base " << name->get() << ", flattened\n"
      << toml::toml_formatter{merged} << "\n";
  return out.str();
}

}  // namespace

std::string ReadSceneText(const std::filesystem::path& file) { return Resolve(file, 0); }

}  // namespace vibrobed::scene::detail
