#include "json_summary.hpp"

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <type_traits>
#include <variant>

#include "vibrobed/archive/bound_columns.hpp"
#include "vibrobed/core/measure/stationarity.hpp"
#include "vibrobed/core/state_hash.hpp"

namespace vibrobed::app {

nlohmann::ordered_json JsonNumber(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

nlohmann::ordered_json StationarityFlagNames(std::uint32_t flags) {
  nlohmann::ordered_json names = nlohmann::ordered_json::array();
  if (flags & kDrift) names.push_back("drift");
  if (flags & kLateTransient) names.push_back("late_transient");
  if (flags & kFewSamples) names.push_back("few_samples");
  return names;
}

namespace {

using J = nlohmann::ordered_json;

// A bound result column's value: a number (null for NaN), the state hash (the one
// unsigned column) in hex, a labelled row as an object of its entries.
J ColumnJson(const archive::ResultColumn& c, const CaseResult& r) {
  return std::visit(
      [&](auto get) -> J {
        const auto v = get(r);
        using V = std::remove_const_t<decltype(v)>;
        if constexpr (std::is_same_v<V, std::span<const double>>) {
          J row = J::object();
          for (std::size_t k = 0; k < c.labels.size() && k < v.size(); ++k) row[std::string(c.labels[k])] = JsonNumber(v[k]);
          return row;
        } else if constexpr (std::is_same_v<V, double>) {
          return JsonNumber(v);
        } else if constexpr (std::is_same_v<V, std::uint64_t>) {
          return HashToHex(v);
        } else {
          return v;
        }
      },
      c.field);
}

// The result columns of one summary group, keyed by their names in the archive.
void AddColumns(J& j, archive::SummaryGroup group, const CaseResult& r) {
  for (const archive::ResultColumn& c : archive::ResultColumns()) {
    if (c.summary == group) j[std::string(archive::ColumnKey(c.name))] = ColumnJson(c, r);
  }
}

}  // namespace

std::string CaseSummaryJson(const SceneDef& scene, const CaseResult& r, const std::vector<std::string>& overrides) {
  J j;
  j["scene"] = scene.name;
  // The parameters the case ran with: every --set as given, and the key physics values.
  J set = J::object();
  for (const auto& kv : overrides) {
    const auto eq = kv.find('=');
    set[kv.substr(0, eq)] = eq == std::string::npos ? "" : kv.substr(eq + 1);
  }
  j["params"] = {
      {"set", set},
      {"grains",
       {{"count", scene.grains.count}, {"shape", scene.grains.shape == GrainShape::kPoeschel ? "poeschel" : "disc"}}},
      {"contact",
       {{"k", JsonNumber(scene.contact.k)},
        {"gamma", JsonNumber(scene.contact.gamma)},
        {"stiffness_scale", JsonNumber(scene.contact.stiffness_scale)}}},
      {"drive",
       {{"enabled", scene.drive.enabled},
        {"gamma", JsonNumber(scene.drive.gamma)},
        {"omega", JsonNumber(scene.drive.omega)},
        {"ramp_periods", JsonNumber(scene.drive.ramp_periods)}}},
      {"tube",
       {{"enabled", scene.tube.enabled},
        {"dc", scene.tube.enabled ? JsonNumber(scene.tube.dc) : J(nullptr)},
        {"hs", JsonNumber(scene.tube.hs)},
        {"hc", JsonNumber(scene.tube.hc)},
        {"columns", scene.tube.columns}}},
      {"run",
       {{"periods", JsonNumber(scene.run.periods)},
        {"transient_periods", scene.run.transient_periods},
        {"dt", JsonNumber(scene.run.dt)},
        {"seed", scene.run.seed},
        {"wall_time_limit_s", JsonNumber(scene.run.wall_time_limit_s)},
        {"torn_strain", JsonNumber(scene.run.torn_strain)}}},
      {"init",
       {{"settle_dt_factor", JsonNumber(scene.init.settle_dt_factor)},
        {"preshake_periods", scene.init.preshake_periods},
        {"preshake_gamma", JsonNumber(scene.init.preshake_gamma)},
        {"preshake_omega", JsonNumber(scene.init.preshake_omega)}}}};
  j["status"] = StatusName(r.status);
  j["reason"] = r.reason;
  AddColumns(j, archive::SummaryGroup::kRun, r);
  j["sub_particles"] = scene.grains.count * (scene.grains.shape == GrainShape::kPoeschel ? 5 : 1);
  j["seed"] = r.seed;
  AddColumns(j, archive::SummaryGroup::kMeasures, r);
  // I against its noise floor (docs/STATISTICS.md 6): the excess and its significance in
  // units of the floor's spread (the sem of I - floor of this one case).
  j["I_excess"] = JsonNumber(r.I - r.I_noise_floor);
  j["I_excess_sem"] = JsonNumber(r.I_noise_sd);
  j["I_ratio"] = JsonNumber(r.I_noise_floor > 0 ? r.I / r.I_noise_floor : std::nan(""));
  j["stationarity"] = {{"delta_z", StationarityFlagNames(r.stationarity_flags & 0xffu)},
                       {"I_period", StationarityFlagNames(r.stationarity_flags >> kIFlagShift)},
                       {"stationary", r.stationarity_flags == 0}};
  J monitors = J::object();
  AddColumns(monitors, archive::SummaryGroup::kMonitors, r);
  j["monitors"] = monitors;
  AddColumns(j, archive::SummaryGroup::kProfile, r);
  // The bed measurements the scene named (absent when none was): window means and sems.
  if (r.bed.phases > 0) {
    j["bed_phases"] = r.bed.phases;
    for (const BedScalar& s : BedScalars()) {
      if (!s.Measured(r.bed)) continue;
      j[s.name] = JsonNumber(s.Of(r.bed).mean);
      j[s.name + "_sem"] = JsonNumber(s.Of(r.bed).sem);
    }
  }
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace vibrobed::app
