// Campaign files: a base scene, overrides for every case, sweep axes and
// per-case overrides. Individual cases are built (and may fail) later.
#include "vibrobed/scene/campaign_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "cross_checks.hpp"
#include "scene_keys.hpp"
#include "toml_limits.hpp"
#include "toml_util.hpp"
#include "vibrobed/scene/input_limits.hpp"

namespace vibrobed::scene {
namespace {

const std::vector<std::string> kSections = {"campaign", "set", "axes", "override", "adaptive"};
const std::vector<std::string> kAdaptiveKeys = {"target_sem_delta_z", "target_sem_I", "min_replicas",
                                                "max_replicas", "batch",        "max_failures"};
const std::vector<std::string> kCampaignKeys = {"name",   "scene",     "replicas",
                                                "seed",   "case_seed", "output",
                                                "case_wall_time_limit_s"};
const std::vector<std::string> kOverrideKeys = {"where", "set"};

// Errors located in the campaign file.
struct Reporter {
  std::string file;

  [[noreturn]] void Fail(int line, const std::string& key, const std::string& reason) const {
    throw InputError(file, line, key, reason);
  }
  std::string Origin(int line) const { return fmt::format("{}:{}", file, line); }
};

std::string UnknownName(std::string_view what, std::string_view name, const std::vector<std::string>& known) {
  std::string reason = fmt::format("unknown {} '{}'", what, name);
  if (auto near = detail::Nearest(name, known)) return reason + fmt::format(", did you mean '{}'?", *near);
  return reason + fmt::format(" (expected one of: {})", detail::JoinNames(known));
}

bool IsScalar(const toml::node& n) {
  return n.is_integer() || n.is_floating_point() || n.is_string() || n.is_boolean();
}

AxisValue MakeAxisValue(const toml::node& n, std::size_t index) {
  AxisValue value;
  value.value = detail::MakeSceneValue(n);
  value.toml_text = value.value.text();
  value.line = detail::LineOf(n);
  value.is_number = n.is_integer() || n.is_floating_point();
  value.number = value.is_number ? n.value<double>().value_or(0.0) : static_cast<double>(index);
  return value;
}

bool SameValue(const AxisValue& a, const AxisValue& b) {
  if (a.is_number != b.is_number) return false;
  return a.is_number ? a.number == b.number : a.toml_text == b.toml_text;
}

const toml::table* SectionTable(const toml::table& root, std::string_view name, const Reporter& report) {
  const toml::node* node = root.get(name);
  if (node == nullptr) return nullptr;
  if (const toml::table* table = node->as_table()) return table;
  report.Fail(detail::LineOf(*node), std::string(name),
              fmt::format("[{}] must be a table, got {}", name, detail::TypeName(*node)));
}

// Every case's seed is derived from campaign.seed, its parameter values and its replica: a [set],
// axis or override of run.seed would be silently replaced.
void RefuseSeedKey(const std::string& key, int line, const Reporter& report) {
  if (key == "run.seed") {
    report.Fail(line, key,
                "cannot be set in a campaign: each case's seed comes from campaign.seed, its parameter values and its "
                "replica (set "
                "campaign.seed, or use replicas for more seeds)");
  }
}

// Validate one scene override on its own and on a copy of the base scene:
// the key's own checks, then the bounds of physical sense and size (a case of
// 0 or 1e300 steps is refused here, not run; other cross-field problems make
// only the cases concerned fail, when they run).
void CheckSceneValue(const SceneDocument& base, const detail::FlatEntry& entry, const Reporter& report) {
  RefuseSeedKey(entry.key, entry.line, report);
  if (auto problem = detail::CheckValue(entry.key, *entry.value)) {
    const int line = problem->at != nullptr ? detail::LineOf(*problem->at) : entry.line;
    report.Fail(line, entry.key, problem->reason);
  }
  SceneDocument probe = base;
  probe.Set(entry.key, detail::MakeSceneValue(*entry.value), report.Origin(entry.line));
  if (auto problem = detail::FindBoundsProblem(probe.Convert())) {
    if (detail::FindBoundsProblem(base.Convert())) return;  // the base scene's own, reported when it is built
    if (problem->key == entry.key) report.Fail(entry.line, entry.key, problem->reason);
    report.Fail(entry.line, entry.key, fmt::format("with this value, {}: {}", problem->key, problem->reason));
  }
}

std::string RequiredString(const toml::table& table, std::string_view key, const Reporter& report, int table_line,
                           std::size_t max_length) {
  const toml::node* node = table.get(key);
  const std::string dotted = fmt::format("campaign.{}", key);
  if (node == nullptr) report.Fail(table_line, dotted, "missing (required)");
  const auto* s = node->as_string();
  if (s == nullptr) {
    report.Fail(detail::LineOf(*node), dotted, fmt::format("expected a string, got {}", detail::TypeName(*node)));
  }
  if (s->get().empty()) report.Fail(detail::LineOf(*node), dotted, "must not be empty");
  if (auto problem = detail::NameProblem(s->get(), max_length)) report.Fail(detail::LineOf(*node), dotted, *problem);
  return s->get();
}

std::int64_t IntegerAtLeast(const toml::node& node, std::string_view key, std::int64_t lo, std::int64_t hi,
                            const Reporter& report) {
  const std::string dotted = fmt::format("campaign.{}", key);
  const auto* i = node.as_integer();
  if (i == nullptr) {
    report.Fail(detail::LineOf(node), dotted, fmt::format("expected an integer, got {}", detail::TypeName(node)));
  }
  if (i->get() < lo || i->get() > hi) {
    report.Fail(detail::LineOf(node), dotted, fmt::format("must be in [{}, {}], got {}", lo, hi, i->get()));
  }
  return i->get();
}

void ParseCampaignSection(const toml::table& table, int table_line, CampaignDef& c, const Reporter& report) {
  for (const auto& [key, node] : detail::InFileOrder(table)) {
    if (std::find(kCampaignKeys.begin(), kCampaignKeys.end(), key->str()) == kCampaignKeys.end()) {
      report.Fail(detail::LineOf(*key), fmt::format("campaign.{}", key->str()),
                  UnknownName("key", key->str(), kCampaignKeys));
    }
  }
  c.name = table.contains("name") ? RequiredString(table, "name", report, table_line, kMaxNameLength)
                                  : c.file.stem().string();
  if (auto problem = detail::NameProblem(c.name, kMaxNameLength); problem && !table.contains("name")) {
    report.Fail(
        table_line, "campaign.name",
        fmt::format("the default name, the campaign file's name without extension: {}; set campaign.name", *problem));
  }
  const std::string scene = RequiredString(table, "scene", report, table_line, kMaxPathLength);
  c.scene_file = std::filesystem::path(scene).is_absolute() ? std::filesystem::path(scene)
                                                            : (c.file.parent_path() / scene).lexically_normal();
  if (const toml::node* n = table.get("replicas")) {
    c.replicas = static_cast<int>(IntegerAtLeast(*n, "replicas", 1, kMaxCases, report));
    c.replicas_given = true;
  }
  if (const toml::node* n = table.get("seed")) {
    c.seed =
        static_cast<std::uint64_t>(IntegerAtLeast(*n, "seed", 0, std::numeric_limits<std::int64_t>::max(), report));
  }
  if (const toml::node* n = table.get("case_seed")) {
    c.case_seed = static_cast<std::uint64_t>(
        IntegerAtLeast(*n, "case_seed", 0, std::numeric_limits<std::int64_t>::max(), report));
    c.case_seed_line = detail::LineOf(*n);
  }
  c.output =
      table.contains("output") ? RequiredString(table, "output", report, table_line, kMaxPathLength) : c.name + ".h5";
  if (const toml::node* n = table.get("case_wall_time_limit_s")) {
    const std::optional<double> v = n->is_number() ? n->value<double>() : std::nullopt;
    if (!v || !(*v >= 0.0) || *v == std::numeric_limits<double>::infinity()) {
      report.Fail(detail::LineOf(*n), "campaign.case_wall_time_limit_s", "expected a number >= 0 (0: no limit)");
    }
    c.case_wall_time_limit_s = *v;
  }
}

void ParseAdaptive(const toml::table& table, CampaignDef& c, const Reporter& report) {
  AdaptiveDef& a = c.adaptive;
  a.enabled = true;
  a.line = detail::LineOf(table);
  for (const auto& [key, node] : detail::InFileOrder(table)) {
    const std::string dotted = fmt::format("adaptive.{}", key->str());
    if (std::find(kAdaptiveKeys.begin(), kAdaptiveKeys.end(), key->str()) == kAdaptiveKeys.end()) {
      report.Fail(detail::LineOf(*key), dotted, UnknownName("key", key->str(), kAdaptiveKeys));
    }
  }
  auto number = [&](std::string_view key, bool required) -> double {
    const toml::node* n = table.get(key);
    const std::string dotted = fmt::format("adaptive.{}", key);
    if (n == nullptr) {
      if (required) report.Fail(a.line, dotted, "missing (required in [adaptive])");
      return 0.0;
    }
    const std::optional<double> v = n->is_number() ? n->value<double>() : std::nullopt;
    if (!v || !std::isfinite(*v) || !(*v > 0.0)) {
      report.Fail(detail::LineOf(*n), dotted,
                  fmt::format("expected a finite number > 0, got {}", detail::TomlText(*n)));
    }
    return *v;
  };
  auto integer = [&](std::string_view key, int fallback, int lo) -> int {
    const toml::node* n = table.get(key);
    if (n == nullptr) return fallback;
    const auto* i = n->as_integer();
    const std::string dotted = fmt::format("adaptive.{}", key);
    if (i == nullptr) {
      report.Fail(detail::LineOf(*n), dotted, fmt::format("expected an integer, got {}", detail::TypeName(*n)));
    }
    if (i->get() < lo || i->get() > kMaxCases) {
      report.Fail(detail::LineOf(*n), dotted, fmt::format("must be in [{}, {}], got {}", lo, kMaxCases, i->get()));
    }
    return static_cast<int>(i->get());
  };
  a.target_sem_delta_z = number("target_sem_delta_z", true);
  a.target_sem_I = number("target_sem_I", false);
  a.min_replicas = integer("min_replicas", a.min_replicas, 2);
  a.max_replicas = integer("max_replicas", std::max(a.max_replicas, a.min_replicas), 2);
  if (a.max_replicas < a.min_replicas) {
    const toml::node* n = table.get("max_replicas");
    report.Fail(detail::LineOf(*n), "adaptive.max_replicas",
                fmt::format("must be >= adaptive.min_replicas ({}), got {}", a.min_replicas, a.max_replicas));
  }
  a.batch = integer("batch", a.batch, 1);
  a.max_failures = integer("max_failures", std::max(2, a.max_replicas / 4), 1);
  if (c.replicas_given) {
    report.Fail(a.line, "campaign.replicas",
                "an adaptive campaign sets its replicas in [adaptive] (min_replicas, max_replicas): remove "
                "campaign.replicas");
  }
}

// Flattened entries, each key at most once ("a.b" and a.b are the same key).
std::vector<detail::FlatEntry> UniqueEntries(const toml::table& table, const Reporter& report) {
  std::vector<detail::FlatEntry> entries = detail::Flatten(table);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (entries[i].key == entries[j].key) {
        report.Fail(entries[i].line, entries[i].key, fmt::format("given twice (first on line {})", entries[j].line));
      }
    }
  }
  return entries;
}

void ParseSet(const toml::table& table, SceneDocument& base, CampaignDef& c, const Reporter& report) {
  for (const detail::FlatEntry& entry : UniqueEntries(table, report)) {
    CheckSceneValue(base, entry, report);
    SceneSetting setting{entry.key, detail::MakeSceneValue(*entry.value), entry.line};
    base.Set(entry.key, setting.value, report.Origin(entry.line));
    c.set.push_back(std::move(setting));
  }
}

// The grid's size, from the axis lengths alone, before any value is checked or
// case planned. The product is overflow-checked: 2^64 points must not wrap to 0.
void CheckGridSize(const std::vector<detail::FlatEntry>& entries, int replicas, const Reporter& report) {
  std::uint64_t points = 1;
  bool overflow = false;
  for (const detail::FlatEntry& entry : entries) {
    const toml::array* list = entry.value->as_array();
    if (list == nullptr) continue;  // reported with the axis
    if (static_cast<std::int64_t>(list->size()) > kMaxAxisValues) {
      report.Fail(entry.line, entry.key,
                  fmt::format("an axis of {} values, more than the limit of {}", list->size(), kMaxAxisValues));
    }
    overflow = overflow || __builtin_mul_overflow(points, std::uint64_t{list->size()}, &points);
  }
  std::uint64_t cases = 0;
  overflow = overflow || __builtin_mul_overflow(points, static_cast<std::uint64_t>(replicas), &cases);
  if (overflow || cases > static_cast<std::uint64_t>(kMaxCases)) {
    const std::string size = overflow ? std::string("more than 2^64 - 1 cases")
                                      : fmt::format("{} grid points x {} replicas = {} cases", points, replicas, cases);
    report.Fail(entries.front().line, "axes",
                fmt::format("the grid (the product of the {} axis lengths) gives {}, more than the limit of {} cases "
                            "per campaign",
                            entries.size(), size, kMaxCases));
  }
}

void ParseAxes(const toml::table& table, const SceneDocument& base, CampaignDef& c, const Reporter& report) {
  const std::vector<detail::FlatEntry> entries = UniqueEntries(table, report);
  if (!entries.empty()) CheckGridSize(entries, c.replicas, report);
  for (const detail::FlatEntry& entry : entries) {
    const toml::array* list = entry.value->as_array();
    if (list == nullptr) {
      report.Fail(
          entry.line, entry.key,
          fmt::format("an axis must be a list of values, e.g. [5.0, 6.0], got {}", detail::TypeName(*entry.value)));
    }
    if (list->empty()) report.Fail(entry.line, entry.key, "an axis must list at least one value");
    RefuseSeedKey(entry.key, entry.line, report);
    for (const SceneSetting& setting : c.set) {
      if (setting.key == entry.key) report.Fail(entry.line, entry.key, "is both an axis and in [set]");
    }
    Axis axis{entry.key, {}};
    for (std::size_t i = 0; i < list->size(); ++i) {
      const toml::node& element = *list->get(i);
      const int line = detail::LineOf(element);
      if (!IsScalar(element)) {
        report.Fail(
            line, entry.key,
            fmt::format("axis values must be scalars (number, string or boolean), got {}", detail::TypeName(element)));
      }
      CheckSceneValue(base, {entry.key, &element, line}, report);
      AxisValue value = MakeAxisValue(element, i);
      for (const AxisValue& seen : axis.values) {
        if (SameValue(seen, value))
          report.Fail(line, entry.key, fmt::format("value {} is listed twice", value.toml_text));
      }
      axis.values.push_back(std::move(value));
    }
    c.axes.push_back(std::move(axis));
  }
}

const Axis* FindAxis(const CampaignDef& c, std::string_view key) {
  for (const Axis& axis : c.axes) {
    if (axis.key == key) return &axis;
  }
  return nullptr;
}

std::vector<std::string> AxisKeys(const CampaignDef& c) {
  std::vector<std::string> keys;
  for (const Axis& axis : c.axes) keys.push_back(axis.key);
  return keys;
}

const toml::table& OverridePart(const toml::table& table, std::string_view part, int line, const Reporter& report) {
  const std::string key = fmt::format("override.{}", part);
  const toml::node* node = table.get(part);
  if (node == nullptr) report.Fail(line, key, "missing (each [[override]] needs where and set)");
  const toml::table* sub = node->as_table();
  if (sub == nullptr) {
    report.Fail(detail::LineOf(*node), key,
                fmt::format("expected an inline table {{ \"section.key\" = value }}, got {}", detail::TypeName(*node)));
  }
  if (sub->empty()) report.Fail(detail::LineOf(*node), key, "must not be empty");
  return *sub;
}

CaseOverride ParseOneOverride(const toml::table& table, const SceneDocument& base, const CampaignDef& c,
                              const Reporter& report) {
  CaseOverride override_def;
  override_def.line = detail::LineOf(table);
  for (const auto& [key, node] : detail::InFileOrder(table)) {
    if (std::find(kOverrideKeys.begin(), kOverrideKeys.end(), key->str()) == kOverrideKeys.end()) {
      report.Fail(detail::LineOf(*key), fmt::format("override.{}", key->str()),
                  UnknownName("key", key->str(), kOverrideKeys));
    }
  }
  for (const detail::FlatEntry& entry :
       UniqueEntries(OverridePart(table, "where", override_def.line, report), report)) {
    const Axis* axis = FindAxis(c, entry.key);
    if (axis == nullptr) {
      std::string reason = fmt::format("'{}' is not an axis", entry.key);
      if (auto near = detail::Nearest(entry.key, AxisKeys(c))) reason += fmt::format(", did you mean '{}'?", *near);
      report.Fail(entry.line, entry.key,
                  fmt::format("{} (where keys must be [axes] keys: {})", reason, detail::JoinNames(AxisKeys(c))));
    }
    if (!IsScalar(*entry.value)) {
      report.Fail(entry.line, entry.key,
                  fmt::format("expected a scalar value, got {}", detail::TypeName(*entry.value)));
    }
    const AxisValue wanted = MakeAxisValue(*entry.value, 0);
    const auto match = std::find_if(axis->values.begin(), axis->values.end(),
                                    [&](const AxisValue& v) { return SameValue(v, wanted); });
    if (match == axis->values.end()) {
      std::vector<std::string> texts;
      for (const AxisValue& v : axis->values) texts.push_back(v.toml_text);
      report.Fail(
          entry.line, entry.key,
          fmt::format("value {} is not among the axis values [{}]", wanted.toml_text, detail::JoinNames(texts)));
    }
    override_def.where.emplace_back(entry.key, *match);
  }
  for (const detail::FlatEntry& entry : UniqueEntries(OverridePart(table, "set", override_def.line, report), report)) {
    if (FindAxis(c, entry.key) != nullptr) {
      report.Fail(entry.line, entry.key, "an [[override]] may not set an axis key");
    }
    CheckSceneValue(base, entry, report);
    override_def.set.push_back({entry.key, detail::MakeSceneValue(*entry.value), entry.line});
  }
  return override_def;
}

void ParseOverrides(const toml::node& node, const SceneDocument& base, CampaignDef& c, const Reporter& report) {
  const toml::array* list = node.as_array();
  if (list == nullptr || !list->is_array_of_tables()) {
    report.Fail(detail::LineOf(node), "override", "write per-case overrides as [[override]] tables");
  }
  for (const toml::node& element : *list) {
    c.overrides.push_back(ParseOneOverride(*element.as_table(), base, c, report));
  }
}

}  // namespace

namespace {

// Shared by LoadCampaign and ParseCampaign; `scene_text` given means the scene
// is not read from disk (a campaign stored in an archive).
CampaignDef ParseCampaignText(std::string text, const std::filesystem::path& file,
                              const std::optional<std::string>& given_scene_text) {
  CampaignDef c;
  c.file = file;
  const Reporter report{file.string()};
  c.text = std::move(text);
  const toml::table root = detail::ParseToml(c.text, report.file);

  for (const auto& [key, node] : detail::InFileOrder(root)) {
    if (std::find(kSections.begin(), kSections.end(), key->str()) == kSections.end()) {
      std::string reason = fmt::format("unknown section [{}]", key->str());
      if (auto near = detail::Nearest(key->str(), kSections)) reason += fmt::format(", did you mean [{}]?", *near);
      report.Fail(detail::LineOf(*key), std::string(key->str()),
                  reason + " (sections: [campaign], [set], [axes], [[override]], [adaptive])");
    }
  }
  const toml::table* campaign = SectionTable(root, "campaign", report);
  if (campaign == nullptr) report.Fail(0, "campaign", "missing [campaign] section");
  ParseCampaignSection(*campaign, detail::LineOf(*campaign), c, report);

  detail::FileText scene_file_text{given_scene_text, ""};
  if (!given_scene_text) {
    scene_file_text = detail::ReadInputFile(c.scene_file);
    // Its base chain flattened: the archive replays it alone.
    if (scene_file_text.text) scene_file_text.text = detail::ReadSceneText(c.scene_file);
  }
  std::optional<std::string>& scene_text = scene_file_text.text;
  if (!scene_text) {
    report.Fail(detail::LineOf(*campaign->get("scene")), "campaign.scene",
                fmt::format("cannot open scene file '{}': {}{}", c.scene_file.string(), scene_file_text.problem,
                            std::filesystem::path(campaign->get("scene")->value_or(std::string())).is_relative()
                                ? " (relative to the campaign file's directory)"
                                : ""));
  }
  c.scene_text = std::move(*scene_text);
  c.base_scene = std::make_shared<const SceneDocument>(SceneDocument::FromText(c.scene_text, c.scene_file.string()));
  SceneDocument base = *c.base_scene;  // plus the [set], to check the axis and override values on

  if (const toml::table* set = SectionTable(root, "set", report)) ParseSet(*set, base, c, report);
  (void)base.Build();  // gross errors of the base scene are caught here, once
  if (const toml::table* axes = SectionTable(root, "axes", report)) ParseAxes(*axes, base, c, report);
  if (const toml::node* overrides = root.get("override")) ParseOverrides(*overrides, base, c, report);
  if (const toml::table* adaptive = SectionTable(root, "adaptive", report)) ParseAdaptive(*adaptive, c, report);
  // case_seed is the seed of a campaign's only case (what 'vibrobed run --out'
  // stores): with more cases they would all share it.
  if (c.case_seed && (!c.axes.empty() || c.RowsPerGridPoint() != 1 || c.adaptive.enabled)) {
    report.Fail(c.case_seed_line, "campaign.case_seed",
                "only a campaign of one case (no [axes], replicas = 1, no [adaptive]) may fix its case's seed; "
                "use campaign.seed, from which every case's seed is derived");
  }
  return c;
}

}  // namespace

CampaignDef LoadCampaign(const std::filesystem::path& file) {
  detail::FileText text = detail::ReadInputFile(file);
  if (!text.text) throw InputError(file.string(), 0, "", "cannot open campaign file: " + text.problem);
  return ParseCampaignText(std::move(*text.text), file, std::nullopt);
}

CampaignDef ParseCampaign(std::string_view text, std::string_view source_name, std::string_view scene_text) {
  return ParseCampaignText(std::string(text), std::filesystem::path(source_name), std::string(scene_text));
}

}  // namespace vibrobed::scene
