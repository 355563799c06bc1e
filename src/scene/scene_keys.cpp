// The scene key table: one entry per "section.key", each with its own
// conversion and range check. Cross-field rules live in cross_checks.cpp.
#include "scene_keys.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "vibrobed/core/measure/bed_measures.hpp"
#include "vibrobed/scene/input_limits.hpp"

namespace vibrobed::scene::detail {
namespace {

constexpr int kMaxGrains = 100000;
constexpr int kMaxInt = std::numeric_limits<int>::max();
constexpr std::size_t kMaxShownValue = 40;

using Apply = void (*)(SceneDef&, const toml::node&);

struct KeySpec {
  std::string_view section;
  std::string_view key;
  Apply apply;
};

[[noreturn]] void Fail(const toml::node& at, std::string reason) { throw ValueError{std::move(reason), &at}; }

// "string \"fast\"", shortened for long arrays.
std::string Got(const toml::node& n) {
  std::string text = TomlText(n);
  if (text.size() > kMaxShownValue) text = text.substr(0, kMaxShownValue) + "...";
  return fmt::format("{} {}", TypeName(n), text);
}

// Finite, and 0 or of a magnitude that makes sense in paper units: 1e-300 or
// 1e308 is a typo or an attack, and would give 0 or 1e300 steps or wall discs.
double Number(const toml::node& n) {
  double v = 0.0;
  if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    if (!std::isfinite(f->get())) Fail(n, fmt::format("must be a finite number, got {}", TomlText(n)));
    v = f->get();
  } else {
    Fail(n, fmt::format("expected a number, got {}", Got(n)));
  }
  if (std::abs(v) > kMaxMagnitude) {
    Fail(n, fmt::format("must be at most {:g} in magnitude (paper units), got {:g}", kMaxMagnitude, v));
  }
  if (v != 0.0 && std::abs(v) < kMinMagnitude) {
    Fail(n, fmt::format("must be 0 or at least {:g} in magnitude (paper units), got {:g}", kMinMagnitude, v));
  }
  return v;
}

double Positive(const toml::node& n) {
  const double v = Number(n);
  if (!(v > 0.0)) Fail(n, fmt::format("must be > 0, got {}", v));
  return v;
}

double NonNegative(const toml::node& n) {
  const double v = Number(n);
  if (!(v >= 0.0)) Fail(n, fmt::format("must be >= 0, got {}", v));
  return v;
}

double AtLeast(const toml::node& n, double lo, std::string_view why) {
  const double v = Number(n);
  if (!(v >= lo)) Fail(n, fmt::format("must be >= {:g} ({}), got {:g}", lo, why, v));
  return v;
}

// contact.stiffness_scale: the cost grows as sqrt(s) (steps) and the model leaves the
// soft-grain regime below 1; outside [kMinStiffnessScale, kMaxStiffnessScale] it is a typo.
constexpr double kMinStiffnessScale = 0.01;
constexpr double kMaxStiffnessScale = 10000.0;
double StiffnessScaleValue(const toml::node& n) {
  const double v = Number(n);
  if (!(v >= kMinStiffnessScale && v <= kMaxStiffnessScale)) {
    Fail(n, fmt::format("must be in [{:g}, {:g}] (a factor on every stiffness; the step shrinks as 1/sqrt(s)), got {:g}",
                        kMinStiffnessScale, kMaxStiffnessScale, v));
  }
  return v;
}

double Phase(const toml::node& n) {
  const double v = Number(n);
  if (!(v >= 0.0 && v < 1.0)) Fail(n, fmt::format("must be a phase in [0, 1), got {}", v));
  return v;
}

double Fraction(const toml::node& n) {
  const double v = Number(n);
  if (!(v > 0.0 && v <= 1.0)) Fail(n, fmt::format("must be in (0, 1], got {}", v));
  return v;
}

std::int64_t Integer(const toml::node& n) {
  if (const auto* i = n.as_integer()) return i->get();
  if (n.is_floating_point()) {
    Fail(n, fmt::format("expected an integer, got float {} (write integers without a decimal point)", TomlText(n)));
  }
  Fail(n, fmt::format("expected an integer, got {}", Got(n)));
}

int IntIn(const toml::node& n, int lo, int hi) {
  const std::int64_t v = Integer(n);
  if (v < lo || v > hi) {
    if (hi == kMaxInt) Fail(n, fmt::format("must be >= {}, got {}", lo, v));
    Fail(n, fmt::format("must be in [{}, {}], got {}", lo, hi, v));
  }
  return static_cast<int>(v);
}

int NonNegativeInt(const toml::node& n) { return IntIn(n, 0, kMaxInt); }

std::uint64_t Seed(const toml::node& n) {
  const std::int64_t v = Integer(n);
  if (v < 0) Fail(n, fmt::format("must be >= 0, got {}", v));
  return static_cast<std::uint64_t>(v);
}

bool Bool(const toml::node& n) {
  if (const auto* b = n.as_boolean()) return b->get();
  Fail(n, fmt::format("expected true or false, got {}", Got(n)));
}

std::string String(const toml::node& n) {
  if (const auto* s = n.as_string()) return s->get();
  Fail(n, fmt::format("expected a string, got {}", Got(n)));
}

std::string NonEmptyString(const toml::node& n) {
  std::string s = String(n);
  if (s.empty()) Fail(n, "must not be empty");
  return s;
}

// A name shown in messages and stored in archives: bounded, one printable line.
std::string Name(const toml::node& n) {
  std::string s = NonEmptyString(n);
  if (auto problem = NameProblem(s, kMaxNameLength)) Fail(n, *problem);
  return s;
}

std::string QuotedList(std::span<const std::string> names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "\"" : ", \"") + name + "\"";
  return text;
}

// A string among `options`, else an error listing them (and the nearest one).
std::string OneOf(const toml::node& n, std::span<const std::string> options, std::string_view what) {
  std::string s = String(n);
  if (std::find(options.begin(), options.end(), s) != options.end()) return s;
  std::string reason = fmt::format("unknown {} \"{}\"", what, s);
  if (auto near = Nearest(s, options)) reason += fmt::format(", did you mean \"{}\"?", *near);
  reason += fmt::format(" (expected one of {})", QuotedList(options));
  Fail(n, std::move(reason));
}

template <class E, std::size_t N>
E Choice(const toml::node& n, const std::array<std::pair<std::string_view, E>, N>& options, std::string_view what) {
  std::vector<std::string> names;
  names.reserve(N);
  for (const auto& option : options) names.emplace_back(option.first);
  const std::string s = OneOf(n, names, what);
  for (const auto& option : options) {
    if (option.first == s) return option.second;
  }
  return options[0].second;  // unreachable: OneOf accepted s
}

// An array of distinct names, each among `allowed`.
std::vector<std::string> NameList(const toml::node& n, std::span<const std::string> allowed, std::string_view what) {
  const toml::array* array = n.as_array();
  if (array == nullptr) Fail(n, fmt::format("expected an array of {} names, got {}", what, Got(n)));
  std::vector<std::string> names;
  for (const toml::node& element : *array) {
    std::string name = OneOf(element, allowed, what);
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      Fail(element, fmt::format("{} \"{}\" is listed twice", what, name));
    }
    names.push_back(std::move(name));
  }
  return names;
}

bool Listed(const std::vector<std::string>& names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

const std::vector<std::string> kEffectNames = {"vibration", "bottom_plate",     "side_containment",
                                               "gravity",   "internal_damping", std::string(kTubeEffect)};
const std::vector<std::string> kMeasurementNames = {"delta_z",    "flow",       "monitors",
                                                    "energy",     "fields",     "tube_force",
                                                    "mouth_flux", std::string(kSnapshotsMeasurement)};

void ApplyEffects(SceneDef& d, const toml::node& n) {
  const std::vector<std::string> names = NameList(n, kEffectNames, "effect");
  d.drive.enabled = Listed(names, "vibration");
  d.plate.enabled = Listed(names, "bottom_plate");
  d.containment.enabled = Listed(names, "side_containment");
  d.gravity.enabled = Listed(names, "gravity");
  d.internal_damping = Listed(names, "internal_damping");
  // "tube": the tube is on iff a [tube] section exists (checked across fields).
}

void ApplyMeasurements(SceneDef& d, const toml::node& n) {
  const std::vector<std::string> names = NameList(n, kMeasurementNames, "measurement");
  d.measure.delta_z = Listed(names, "delta_z");
  d.measure.flow = Listed(names, "flow");
  d.measure.monitors = Listed(names, "monitors");
  d.measure.energy = Listed(names, "energy");
  d.measure.fields = Listed(names, "fields");
  d.measure.tube_force = Listed(names, "tube_force");
  d.measure.mouth_flux = Listed(names, "mouth_flux");
  // "snapshots": needs snapshot_every > 0 or snapshot_phases (checked across fields).
}

void ApplySnapshotPhases(SceneDef& d, const toml::node& n) {
  const toml::array* array = n.as_array();
  if (array == nullptr) Fail(n, fmt::format("expected an array of phases in [0, 1), got {}", Got(n)));
  std::vector<double> phases;
  if (array->size() > kMaxSnapshotPhases) {
    Fail(n, fmt::format("{} phases, more than the limit of {}", array->size(), kMaxSnapshotPhases));
  }
  for (const toml::node& element : *array) phases.push_back(Phase(element));
  d.measure.snapshot_phases = std::move(phases);
}

const std::array kShapes = {std::pair{std::string_view("poeschel"), GrainShape::kPoeschel},
                            std::pair{std::string_view("disc"), GrainShape::kDisc}};
const std::array kWalls = {std::pair{std::string_view("discs"), WallKind::kDiscs},
                           std::pair{std::string_view("flat"), WallKind::kFlat},
                           std::pair{std::string_view("none"), WallKind::kNone}};
const std::array kTubeWalls = {std::pair{std::string_view("discs"), WallKind::kDiscs},
                               std::pair{std::string_view("flat"), WallKind::kFlat}};
const std::array kIntegrators = {std::pair{std::string_view("verlet"), Integrator::kVerlet},
                                 std::pair{std::string_view("gear"), Integrator::kGear}};
const std::array kMethods = {std::pair{std::string_view("verlet_list"), NeighbourMethod::kVerletList},
                             std::pair{std::string_view("brute_force"), NeighbourMethod::kBruteForce}};

using N = const toml::node&;

const auto kKeys = std::to_array<KeySpec>({
    {"scene", "name", [](SceneDef& d, N n) { d.name = Name(n); }},
    {"scene", "effects", ApplyEffects},
    {"scene", "measurements", ApplyMeasurements},

    {"grains", "count", [](SceneDef& d, N n) { d.grains.count = IntIn(n, 1, kMaxGrains); }},
    {"grains", "shape", [](SceneDef& d, N n) { d.grains.shape = Choice(n, kShapes, "shape"); }},
    {"grains", "centre_radius", [](SceneDef& d, N n) { d.grains.centre_radius = Positive(n); }},
    {"grains", "ring_radius", [](SceneDef& d, N n) { d.grains.ring_radius = Positive(n); }},
    {"grains", "disc_radius", [](SceneDef& d, N n) { d.grains.disc_radius = Positive(n); }},
    {"grains", "sub_mass", [](SceneDef& d, N n) { d.grains.sub_mass = Positive(n); }},

    {"contact", "k", [](SceneDef& d, N n) { d.contact.k = Positive(n); }},
    {"contact", "gamma", [](SceneDef& d, N n) { d.contact.gamma = NonNegative(n); }},
    {"contact", "clip_tensile", [](SceneDef& d, N n) { d.contact.clip_tensile = Bool(n); }},
    {"contact", "stiffness_scale", [](SceneDef& d, N n) { d.contact.stiffness_scale = StiffnessScaleValue(n); }},

    {"vessel", "walls", [](SceneDef& d, N n) { d.vessel.walls = Choice(n, kWalls, "wall kind"); }},
    {"vessel", "width", [](SceneDef& d, N n) { d.vessel.width = Positive(n); }},
    {"vessel", "height", [](SceneDef& d, N n) { d.vessel.height = Positive(n); }},
    {"vessel", "wall_radius", [](SceneDef& d, N n) { d.vessel.wall_radius = Positive(n); }},
    {"vessel", "spacing", [](SceneDef& d, N n) { d.vessel.spacing = Positive(n); }},

    {"drive", "gamma", [](SceneDef& d, N n) { d.drive.gamma = NonNegative(n); }},
    {"drive", "omega", [](SceneDef& d, N n) { d.drive.omega = Positive(n); }},
    {"drive", "ramp_periods", [](SceneDef& d, N n) { d.drive.ramp_periods = NonNegative(n); }},

    {"tube", "dc", [](SceneDef& d, N n) { d.tube.dc = Positive(n); }},
    {"tube", "hs", [](SceneDef& d, N n) { d.tube.hs = NonNegative(n); }},
    {"tube", "hc", [](SceneDef& d, N n) { d.tube.hc = Positive(n); }},
    {"tube", "columns", [](SceneDef& d, N n) { d.tube.columns = Bool(n); }},
    {"tube", "walls", [](SceneDef& d, N n) { d.tube.walls = Choice(n, kTubeWalls, "tube wall kind"); }},
    {"tube", "wall_radius", [](SceneDef& d, N n) { d.tube.wall_radius = Positive(n); }},
    {"tube", "spacing", [](SceneDef& d, N n) { d.tube.spacing = Positive(n); }},

    {"plate", "k", [](SceneDef& d, N n) { d.plate.k = NonNegative(n); }},
    {"containment", "k", [](SceneDef& d, N n) { d.containment.k = NonNegative(n); }},
    {"gravity", "g", [](SceneDef& d, N n) { d.gravity.g = NonNegative(n); }},

    {"run", "periods", [](SceneDef& d, N n) { d.run.periods = AtLeast(n, 1.0, "whole periods are run"); }},
    {"run", "transient_periods", [](SceneDef& d, N n) { d.run.transient_periods = NonNegativeInt(n); }},
    {"run", "dt", [](SceneDef& d, N n) { d.run.dt = Positive(n); }},
    {"run", "integrator", [](SceneDef& d, N n) { d.run.integrator = Choice(n, kIntegrators, "integrator"); }},
    {"run", "seed", [](SceneDef& d, N n) { d.run.seed = Seed(n); }},
    {"run", "max_dt_fraction", [](SceneDef& d, N n) { d.run.max_dt_fraction = Fraction(n); }},
    {"run", "wall_time_limit_s", [](SceneDef& d, N n) { d.run.wall_time_limit_s = NonNegative(n); }},
    {"run", "torn_strain", [](SceneDef& d, N n) { d.run.torn_strain = Positive(n); }},

    {"init", "lattice_spacing", [](SceneDef& d, N n) { d.init.lattice_spacing = Positive(n); }},
    {"init", "lattice_z0", [](SceneDef& d, N n) { d.init.lattice_z0 = NonNegative(n); }},
    {"init", "lattice_rows", [](SceneDef& d, N n) { d.init.lattice_rows = NonNegativeInt(n); }},
    {"init", "clearance", [](SceneDef& d, N n) { d.init.clearance = NonNegative(n); }},
    {"init", "max_speed", [](SceneDef& d, N n) { d.init.max_speed = NonNegative(n); }},
    {"init", "fill_height", [](SceneDef& d, N n) { d.init.fill_height = Positive(n); }},
    {"init", "drag", [](SceneDef& d, N n) { d.init.drag = NonNegative(n); }},
    {"init", "drag_time", [](SceneDef& d, N n) { d.init.drag_time = NonNegative(n); }},
    {"init", "free_settle_time", [](SceneDef& d, N n) { d.init.free_settle_time = NonNegative(n); }},
    {"init", "settle_dt_factor", [](SceneDef& d, N n) { d.init.settle_dt_factor = Positive(n); }},
    {"init", "preshake_periods", [](SceneDef& d, N n) { d.init.preshake_periods = NonNegativeInt(n); }},
    {"init", "preshake_gamma", [](SceneDef& d, N n) { d.init.preshake_gamma = NonNegative(n); }},
    {"init", "preshake_omega", [](SceneDef& d, N n) { d.init.preshake_omega = Positive(n); }},

    {"neighbour", "method", [](SceneDef& d, N n) { d.neighbour.method = Choice(n, kMethods, "method"); }},
    {"neighbour", "skin", [](SceneDef& d, N n) { d.neighbour.skin = NonNegative(n); }},

    {"measure", "snapshot_every", [](SceneDef& d, N n) { d.measure.snapshot_every = NonNegativeInt(n); }},
    {"measure", "snapshot_phases", ApplySnapshotPhases},
    {"measure", "strobe_phase", [](SceneDef& d, N n) { d.measure.strobe_phase = Phase(n); }},
    {"measure", "phases", [](SceneDef& d, N n) { d.measure.phases = IntIn(n, 1, kMaxMeasurePhases); }},
    {"measure", "field_cell", [](SceneDef& d, N n) { d.measure.field_cell = AtLeast(n, 1.0, "cells of at least 1"); }},
    {"measure", "region_height", [](SceneDef& d, N n) { d.measure.region_height = Positive(n); }},
});

const KeySpec* Find(std::string_view section, std::string_view key) {
  for (const KeySpec& spec : kKeys) {
    if (spec.section == section && spec.key == key) return &spec;
  }
  return nullptr;
}

std::vector<std::string> BuildSectionNames() {
  std::vector<std::string> names;
  for (const KeySpec& spec : kKeys) {
    if (names.empty() || names.back() != spec.section) names.emplace_back(spec.section);
  }
  return names;
}

std::vector<std::string> BuildDottedKeys() {
  std::vector<std::string> keys;
  keys.reserve(std::size(kKeys));
  for (const KeySpec& spec : kKeys) keys.push_back(fmt::format("{}.{}", spec.section, spec.key));
  return keys;
}

// "section.key" for every section that has `key`.
std::vector<std::string> SectionsWithKey(std::string_view key) {
  std::vector<std::string> found;
  for (const KeySpec& spec : kKeys) {
    if (spec.key == key) found.push_back(fmt::format("{}.{}", spec.section, spec.key));
  }
  return found;
}

std::string DidYouMean(const std::vector<std::string>& candidates) {
  std::string text;
  for (const std::string& c : candidates) text += fmt::format("{}'{}'", text.empty() ? "" : " or ", c);
  return fmt::format(", did you mean {}?", text);
}

std::string KeysOf(std::string_view section) {
  std::vector<std::string> keys;
  for (const KeySpec& spec : kKeys) {
    if (spec.section == section) keys.emplace_back(spec.key);
  }
  return JoinNames(keys);
}

}  // namespace

std::optional<std::string> NameProblem(std::string_view s, std::size_t max_length) {
  if (s.size() > max_length) {
    return fmt::format("{} characters, longer than the limit of {}", s.size(), max_length);
  }
  for (const char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      return "must not contain control characters (newline, tab, NUL, ...)";
    }
  }
  return std::nullopt;
}

std::span<const std::string> SectionNames() {
  static const std::vector<std::string> names = BuildSectionNames();
  return names;
}

std::span<const std::string> DottedKeys() {
  static const std::vector<std::string> keys = BuildDottedKeys();
  return keys;
}

bool IsSection(std::string_view section) {
  return std::any_of(kKeys.begin(), kKeys.end(), [&](const KeySpec& s) { return s.section == section; });
}

bool IsKey(std::string_view section, std::string_view key) { return Find(section, key) != nullptr; }

std::string UnknownSectionReason(std::string_view section) {
  std::string reason = fmt::format("unknown section [{}]", section);
  if (auto near = Nearest(section, SectionNames())) return reason + fmt::format(", did you mean [{}]?", *near);
  if (auto owners = SectionsWithKey(section); !owners.empty()) {
    return fmt::format("top-level key '{}' is not allowed{}", section, DidYouMean(owners));
  }
  return reason + fmt::format(" (known sections: {})", JoinNames(SectionNames()));
}

std::string UnknownKeyReason(std::string_view dotted_key) {
  const std::size_t dot = dotted_key.find('.');
  const std::string_view section = dotted_key.substr(0, std::min(dot, dotted_key.size()));
  const std::string_view key = dot == std::string_view::npos ? std::string_view() : dotted_key.substr(dot + 1);
  if (auto near = Nearest(dotted_key, DottedKeys())) return "unknown key" + DidYouMean({*near});
  if (dot == std::string_view::npos) {
    if (auto owners = SectionsWithKey(dotted_key); !owners.empty()) {
      return "expected 'section.key'" + DidYouMean(owners);
    }
    return "expected 'section.key'";
  }
  if (auto owners = SectionsWithKey(key); !owners.empty()) return "unknown key" + DidYouMean(owners);
  if (IsSection(section)) return fmt::format("unknown key (keys of [{}]: {})", section, KeysOf(section));
  return fmt::format("unknown key: {}", UnknownSectionReason(section));
}

void ApplyValue(SceneDef& def, std::string_view section, std::string_view key, const toml::node& value) {
  if (const KeySpec* spec = Find(section, key)) spec->apply(def, value);
}

std::optional<ValueError> CheckValue(std::string_view dotted_key, const toml::node& value) {
  const std::size_t dot = dotted_key.find('.');
  if (dot == std::string_view::npos || !IsKey(dotted_key.substr(0, dot), dotted_key.substr(dot + 1))) {
    return ValueError{UnknownKeyReason(dotted_key), nullptr};
  }
  SceneDef scratch;
  try {
    ApplyValue(scratch, dotted_key.substr(0, dot), dotted_key.substr(dot + 1), value);
  } catch (const ValueError& e) {
    return e;
  }
  return std::nullopt;
}

}  // namespace vibrobed::scene::detail
