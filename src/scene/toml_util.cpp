#include "toml_util.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <sstream>
#include <tuple>

#include "toml_limits.hpp"
#include "vibrobed/scene/input_limits.hpp"
#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::scene::detail {
namespace {

std::tuple<toml::source_index, toml::source_index> PositionOf(const toml::source_region& region) {
  return {region.begin.line, region.begin.column};
}

void FlattenInto(const toml::table& table, const std::string& prefix, std::vector<FlatEntry>& out) {
  for (const auto& [key, node] : InFileOrder(table)) {
    std::string dotted = prefix.empty() ? std::string(key->str()) : prefix + "." + std::string(key->str());
    if (const toml::table* sub = node->as_table()) {
      FlattenInto(*sub, dotted, out);
    } else {
      out.push_back({std::move(dotted), node, LineOf(*node)});
    }
  }
}

std::string FloatText(double v) {
  std::string text = fmt::format("{}", v);
  if (text.find_first_not_of("-0123456789") == std::string::npos) text += ".0";
  return text;
}

}  // namespace

int LineOf(const toml::node& node) { return static_cast<int>(node.source().begin.line); }
int LineOf(const toml::key& key) { return static_cast<int>(key.source().begin.line); }

std::vector<std::pair<const toml::key*, const toml::node*>> InFileOrder(const toml::table& table) {
  std::vector<std::pair<const toml::key*, const toml::node*>> entries;
  entries.reserve(table.size());
  for (const auto& [key, node] : table) entries.emplace_back(&key, &node);
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    return PositionOf(a.first->source()) < PositionOf(b.first->source());
  });
  return entries;
}

std::vector<FlatEntry> Flatten(const toml::table& table) {
  std::vector<FlatEntry> out;
  FlattenInto(table, "", out);
  return out;
}

std::string_view TypeName(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return "array";
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string TomlText(const toml::node& node) {
  if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
  if (const auto* f = node.as_floating_point()) return FloatText(f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const toml::array* a = node.as_array()) {
    std::string text = "[";
    for (std::size_t i = 0; i < a->size(); ++i) {
      if (i > 0) text += ", ";
      text += TomlText(*a->get(i));
    }
    return text + "]";
  }
  if (const toml::table* t = node.as_table()) {
    std::string text = "{";
    bool first = true;
    for (const auto& [key, value] : InFileOrder(*t)) {
      text += first ? " " : ", ";
      first = false;
      text += TomlText(toml::value<std::string>(std::string(key->str()))) + " = " + TomlText(*value);
    }
    return text + (first ? "}" : " }");
  }
  std::ostringstream out;  // strings (quoted and escaped by toml++), dates, times
  node.visit([&](const auto& v) { out << v; });
  return out.str();
}

SceneValue::Impl MakeSceneValueImpl(const toml::node& node) {
  SceneValue::Impl impl;
  node.visit([&](const auto& v) { impl.node = std::make_unique<std::decay_t<decltype(v)>>(v); });
  impl.text = TomlText(node);
  return impl;
}

SceneValue MakeSceneValue(const toml::node& node) {
  return SceneValue(std::make_shared<const SceneValue::Impl>(MakeSceneValueImpl(node)));
}

int EditDistance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

std::optional<std::string> Nearest(std::string_view word, std::span<const std::string> candidates, int max_distance) {
  std::optional<std::string> best;
  // No known name is this long; EditDistance's table would grow with the word.
  if (word.size() > kMaxKeyLength) return best;
  int best_distance = max_distance + 1;
  for (const std::string& candidate : candidates) {
    const int distance = EditDistance(word, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best;
}

std::string JoinNames(std::span<const std::string> names) {
  std::string text;
  for (const std::string& name : names) {
    if (!text.empty()) text += ", ";
    text += name;
  }
  return text;
}

namespace {

// Every key at most kMaxKeyLength characters: no scene or campaign key is longer,
// and the did-you-mean search and the messages then stay small.
void CheckKeyLengths(const toml::node& node, const std::string& source_name) {
  if (const toml::table* table = node.as_table()) {
    for (const auto& [key, value] : *table) {
      if (key.str().size() > kMaxKeyLength) {
        throw InputError(
            source_name, LineOf(key), std::string(key.str().substr(0, 40)),
            fmt::format("key of {} characters, longer than the limit of {}", key.str().size(), kMaxKeyLength));
      }
      CheckKeyLengths(value, source_name);
    }
  } else if (const toml::array* array = node.as_array()) {
    for (const toml::node& element : *array) CheckKeyLengths(element, source_name);
  }
}

}  // namespace

toml::table ParseToml(std::string_view text, const std::string& source_name) {
  if (auto problem = ScanTomlLimits(text)) throw InputError(source_name, problem->line, "", problem->reason);
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(source_name));
  } catch (const toml::parse_error& e) {
    throw InputError(source_name, static_cast<int>(e.source().begin.line), "",
                     fmt::format("TOML syntax error: {}", e.description()));
  }
  CheckKeyLengths(root, source_name);  // depth bounded by the scan above
  return root;
}

}  // namespace vibrobed::scene::detail
