// SceneDocument: a parsed scene file plus overrides, validated into a SceneDef.
#include "vibrobed/scene/scene_file.hpp"

#include <fmt/format.h>

#include <map>
#include <memory>
#include <utility>

#include "cross_checks.hpp"
#include "scene_keys.hpp"
#include "toml_limits.hpp"
#include "toml_util.hpp"

namespace vibrobed::scene {

struct SceneDocument::Impl {
  std::string source_name;
  std::string text;
  toml::table root;
  std::map<std::string, std::string, std::less<>> origins;  // overridden "section.key" -> origin
  // The line of every "section.key" of the parsed file. toml++ does not copy
  // a node's source position with the node, and each case of a campaign works
  // on a copy of the base scene parsed once: its errors find the line here.
  std::shared_ptr<const std::map<std::string, int, std::less<>>> lines;

  // Throw for `key`: at the line of `at` (or of the key's value in the file),
  // or with line 0 and where the value came from when it is an override or a default.
  [[noreturn]] void Fail(const std::string& key, const std::string& reason, const toml::node* at = nullptr) const {
    if (auto it = origins.find(key); it != origins.end()) {
      throw InputError(source_name, 0, key, fmt::format("{} (from {})", reason, it->second));
    }
    if (at == nullptr) at = root.at_path(key).node();
    int line = at != nullptr ? detail::LineOf(*at) : 0;
    if (line <= 0 && lines != nullptr) {
      std::string where = key;  // an element of an array: its own line, "key[i]"
      if (const toml::array* list = root.at_path(key).as_array(); list != nullptr && at != nullptr) {
        for (std::size_t i = 0; i < list->size(); ++i) {
          if (list->get(i) == at) where = fmt::format("{}[{}]", key, i);
        }
      }
      if (auto it = lines->find(where); it != lines->end()) line = it->second;
      if (line <= 0) {
        if (auto it = lines->find(key); it != lines->end()) line = it->second;
      }
    }
    if (line > 0) throw InputError(source_name, line, key, reason);
    throw InputError(source_name, 0, key, fmt::format("{} (default value)", reason));
  }

  bool Lists(std::string_view section, std::string_view key, std::string_view name) const {
    const toml::array* list = root[section][key].as_array();
    if (list == nullptr) return false;
    for (const toml::node& element : *list) {
      if (const auto* s = element.as_string(); s != nullptr && s->get() == name) return true;
    }
    return false;
  }

  // Every section converted and checked key by key, without the cross-field rules.
  SceneDef Convert() const;

  // Store a checked override of "section.key" and remember where it came from.
  void Assign(const std::string& key, const toml::node& value, std::string_view origin);

  void ApplySection(SceneDef& def, const std::string& section, const toml::table& table) const {
    for (const auto& [key, value] : detail::InFileOrder(table)) {
      const std::string dotted = fmt::format("{}.{}", section, key->str());
      if (!detail::IsKey(section, key->str())) {
        throw InputError(source_name, detail::LineOf(*key), dotted, detail::UnknownKeyReason(dotted));
      }
      try {
        detail::ApplyValue(def, section, key->str(), *value);
      } catch (const detail::ValueError& e) {
        Fail(dotted, e.reason, e.at != nullptr ? e.at : value);
      }
    }
  }
};

namespace {

void CollectLines(const toml::table& table, const std::string& prefix, std::map<std::string, int, std::less<>>& out) {
  for (const auto& [key, node] : table) {
    const std::string dotted = prefix.empty() ? std::string(key.str()) : fmt::format("{}.{}", prefix, key.str());
    out.emplace(dotted, detail::LineOf(node));
    if (const toml::table* sub = node.as_table()) CollectLines(*sub, dotted, out);
    if (const toml::array* list = node.as_array()) {
      for (std::size_t i = 0; i < list->size(); ++i) out.emplace(fmt::format("{}[{}]", dotted, i), detail::LineOf(*list->get(i)));
    }
  }
}

}  // namespace

SceneValue::SceneValue() = default;
SceneValue::SceneValue(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
const std::string& SceneValue::text() const {
  static const std::string none;
  return impl_ != nullptr ? impl_->text : none;
}

SceneDocument::SceneDocument(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SceneDocument::SceneDocument(const SceneDocument& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
SceneDocument& SceneDocument::operator=(const SceneDocument& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
SceneDocument::SceneDocument(SceneDocument&&) noexcept = default;
SceneDocument& SceneDocument::operator=(SceneDocument&&) noexcept = default;
SceneDocument::~SceneDocument() = default;

SceneDocument SceneDocument::FromFile(const std::filesystem::path& file) {
  detail::FileText file_text = detail::ReadInputFile(file);
  if (!file_text.text) throw InputError(file.string(), 0, "", "cannot open scene file: " + file_text.problem);
  return FromText(detail::ReadSceneText(file), file.string());
}

SceneDocument SceneDocument::FromText(std::string_view text, std::string_view source_name) {
  auto impl = std::make_unique<Impl>();
  impl->source_name = std::string(source_name);
  impl->text = std::string(text);
  impl->root = detail::ParseToml(impl->text, impl->source_name);
  auto lines = std::make_shared<std::map<std::string, int, std::less<>>>();
  CollectLines(impl->root, "", *lines);
  impl->lines = std::move(lines);
  return SceneDocument(std::move(impl));
}

void SceneDocument::Set(std::string_view dotted_key, std::string_view value_text, std::string_view origin) {
  const std::string key(dotted_key);
  const std::string value_toml = fmt::format("v = {}", value_text);
  if (auto problem = detail::ScanTomlLimits(value_toml)) {
    throw InputError(impl_->source_name, 0, key, fmt::format("{} (from {})", problem->reason, origin));
  }
  // A TOML value ("5", "\"gear\"", "[1, 2]"), else the text as a bare string.
  toml::table parsed;
  try {
    parsed = toml::parse(value_toml, std::string_view(origin));
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
  }
  if (parsed.size() != 1 || !parsed.contains("v")) {
    parsed = toml::table{};
    parsed.insert("v", std::string(value_text));
  }
  if (auto problem = detail::CheckValue(key, *parsed.get("v"))) {
    // `scene.name=2024` means the string "2024": retry a non-string as bare text.
    toml::table bare;
    bare.insert("v", std::string(value_text));
    if (parsed.get("v")->is_string() || detail::CheckValue(key, *bare.get("v"))) {
      throw InputError(impl_->source_name, 0, key, fmt::format("{} (from {})", problem->reason, origin));
    }
    parsed = std::move(bare);
  }
  impl_->Assign(key, *parsed.get("v"), origin);
}

void SceneDocument::Set(std::string_view dotted_key, const SceneValue& value, std::string_view origin) {
  const std::string key(dotted_key);
  if (!value.has_value()) throw InputError(impl_->source_name, 0, key, fmt::format("no value (from {})", origin));
  if (auto problem = detail::CheckValue(key, *value.impl().node)) {
    throw InputError(impl_->source_name, 0, key, fmt::format("{} (from {})", problem->reason, origin));
  }
  impl_->Assign(key, *value.impl().node, origin);
}

void SceneDocument::Impl::Assign(const std::string& key, const toml::node& value, std::string_view origin) {
  const std::size_t dot = key.find('.');
  const std::string section = key.substr(0, dot);
  toml::node* existing = root.get(section);
  if (existing != nullptr && !existing->is_table()) {
    throw InputError(source_name, 0, key,
                     fmt::format("cannot override: '{}' in the file is not a section (from {})", section, origin));
  }
  if (existing == nullptr) existing = root.insert(section, toml::table{}).first->second.as_table();
  existing->as_table()->insert_or_assign(key.substr(dot + 1), value);
  origins.insert_or_assign(key, std::string(origin));
}

SceneDef SceneDocument::Impl::Convert() const {
  SceneDef def;
  for (const auto& [key, node] : detail::InFileOrder(root)) {
    const std::string section(key->str());
    if (!detail::IsSection(section)) {
      throw InputError(source_name, detail::LineOf(*key), section, detail::UnknownSectionReason(section));
    }
    const toml::table* table = node->as_table();
    if (table == nullptr) {
      throw InputError(source_name, detail::LineOf(*key), section,
                       fmt::format("[{}] must be a section (a table), got {}", section, detail::TypeName(*node)));
    }
    ApplySection(def, section, *table);
  }
  def.tube.enabled = root.contains("tube");
  return def;
}

SceneDef SceneDocument::Build() const {
  SceneDef def = impl_->Convert();
  const detail::ListedNames listed{
      .tube_effect = impl_->Lists("scene", "effects", detail::kTubeEffect),
      .snapshots_measurement = impl_->Lists("scene", "measurements", detail::kSnapshotsMeasurement),
  };
  if (auto problem = detail::FindCrossFieldProblem(def, listed)) impl_->Fail(problem->key, problem->reason);
  return def;
}

SceneDef SceneDocument::Convert() const { return impl_->Convert(); }

const std::string& SceneDocument::source_name() const { return impl_->source_name; }
const std::string& SceneDocument::text() const { return impl_->text; }

SceneDef LoadScene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  SceneDocument doc = SceneDocument::FromFile(file);
  for (const std::string& item : overrides) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) {
      throw InputError(file.string(), 0, "",
                       fmt::format("malformed override '{}', expected section.key=value (from --set)", item));
    }
    const auto trim = [](std::string_view s) {
      const std::size_t begin = s.find_first_not_of(" \t");
      if (begin == std::string_view::npos) return std::string_view();
      return s.substr(begin, s.find_last_not_of(" \t") - begin + 1);
    };
    doc.Set(trim(std::string_view(item).substr(0, eq)), trim(std::string_view(item).substr(eq + 1)), "--set");
  }
  return doc.Build();
}

}  // namespace vibrobed::scene
