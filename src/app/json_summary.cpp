#include "json_summary.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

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

std::string CaseSummaryJson(const SceneDef& scene, const CaseResult& r, const std::vector<std::string>& overrides) {
  using J = nlohmann::ordered_json;
  const CaseMonitors& m = r.monitors;
  J overlap = J::object();
  constexpr const char* kNames[] = {"c_c", "c_r", "r_r", "c_v", "r_v", "plate"};
  for (int k = 0; k < kPairClassCount; ++k) overlap[kNames[k]] = JsonNumber(m.max_overlap[k]);
  J profile = J::object();
  for (int k = 0; k < static_cast<int>(Phase::kCount); ++k) profile[kPhaseNames[k]] = JsonNumber(r.profile.seconds[k]);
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
       {{"preshake_periods", scene.init.preshake_periods},
        {"preshake_gamma", JsonNumber(scene.init.preshake_gamma)},
        {"preshake_omega", JsonNumber(scene.init.preshake_omega)}}}};
  j["status"] = StatusName(r.status);
  j["reason"] = r.reason;
  j["fail_step"] = r.fail_step;
  j["steps"] = r.steps;
  j["settle_steps"] = r.settle_steps;
  j["dt"] = JsonNumber(r.dt);
  j["wall_s"] = JsonNumber(r.wall_s);
  j["timed_wall_s"] = JsonNumber(r.timed_wall_s);
  j["sub_particle_steps_per_s"] = JsonNumber(r.sub_particle_steps_per_s);
  j["sub_particles"] = scene.grains.count * (scene.grains.shape == GrainShape::kPoeschel ? 5 : 1);
  j["seed"] = r.seed;
  j["state_hash"] = HashToHex(r.state_hash);
  j["final_kinetic_energy"] = JsonNumber(r.final_kinetic_energy);
  j["delta_z_mean"] = JsonNumber(r.delta_z_mean);
  j["delta_z_sem"] = JsonNumber(r.delta_z_sem);
  j["delta_z_inefficiency"] = JsonNumber(r.delta_z_inefficiency);
  j["delta_z_drift_z"] = JsonNumber(r.delta_z_drift_z);
  j["delta_z_transient"] = r.delta_z_transient;
  j["initial_delta_z"] = JsonNumber(r.initial_delta_z);
  j["z_outside_mean"] = JsonNumber(r.z_outside_mean);
  j["I"] = JsonNumber(r.I);
  j["I_per_period"] = JsonNumber(r.I_per_period);
  j["I_period_sem"] = JsonNumber(r.I_period_sem);
  j["I_period_inefficiency"] = JsonNumber(r.I_period_inefficiency);
  j["I_period_drift_z"] = JsonNumber(r.I_period_drift_z);
  j["I_period_transient"] = r.I_period_transient;
  j["window_periods"] = r.window_periods;
  // I against its noise floor (docs/STATISTICS.md 6): the excess and its significance in
  // units of the floor's spread (the sem of I - floor of this one case).
  j["I_noise_floor"] = JsonNumber(r.I_noise_floor);
  j["I_noise_sd"] = JsonNumber(r.I_noise_sd);
  j["I_noise_walk"] = JsonNumber(r.I_noise_walk);
  j["I_excess"] = JsonNumber(r.I - r.I_noise_floor);
  j["I_excess_sem"] = JsonNumber(r.I_noise_sd);
  j["I_ratio"] = JsonNumber(r.I_noise_floor > 0 ? r.I / r.I_noise_floor : std::nan(""));
  j["stationarity"] = {{"delta_z", StationarityFlagNames(r.stationarity_flags & 0xffu)},
                       {"I_period", StationarityFlagNames(r.stationarity_flags >> kIFlagShift)},
                       {"stationary", r.stationarity_flags == 0}};
  j["monitors"] = {{"max_overlap", overlap},
                   {"max_spring_strain", JsonNumber(m.max_spring_strain)},
                   {"containment_activations", m.containment_activations},
                   {"max_grains_outside", m.max_grains_outside},
                   {"max_tunnelling", m.max_tunnelling},
                   {"mean_tunnelling", JsonNumber(m.mean_tunnelling)},
                   {"max_below_bottom", m.max_below_bottom},
                   {"max_folded_grains", m.max_folded_grains},
                   {"folded_fraction", JsonNumber(m.folded_fraction)},
                   {"containment_per_period", JsonNumber(m.containment_per_period)},
                   {"energy_residual", JsonNumber(m.energy_residual)},
                   {"neighbour_builds", m.neighbour_builds}};
  j["profile_s"] = profile;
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
