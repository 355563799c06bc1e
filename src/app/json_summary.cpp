#include "json_summary.hpp"

#include <fmt/format.h>

#include <cmath>

#include "vibrobed/core/state_hash.hpp"

namespace vibrobed::app {

std::string JsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  return fmt::format("{}", value);
}

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<int>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string CaseSummaryJson(const SceneDef& scene, const CaseResult& r) {
  const CaseMonitors& m = r.monitors;
  std::string overlap;
  static const char* kNames[] = {"c_c", "c_r", "r_r", "c_v", "r_v", "plate"};
  for (int k = 0; k < kPairClassCount; ++k) {
    overlap += fmt::format("{}\"{}\":{}", k ? "," : "", kNames[k], JsonNumber(m.max_overlap[k]));
  }
  std::string profile;
  for (int k = 0; k < static_cast<int>(Phase::kCount); ++k) {
    profile += fmt::format("{}\"{}\":{}", k ? "," : "", kPhaseNames[k], JsonNumber(r.profile.seconds[k]));
  }
  return fmt::format(
      "{{\"scene\":{},\"status\":\"{}\",\"reason\":{},\"fail_step\":{},\"steps\":{},\"settle_steps\":{},"
      "\"dt\":{},\"wall_s\":{},\"timed_wall_s\":{},\"sub_particle_steps_per_s\":{},\"sub_particles\":{},"
      "\"seed\":{},\"state_hash\":\"{}\",\"final_kinetic_energy\":{},"
      "\"delta_z_mean\":{},\"delta_z_sem\":{},\"initial_delta_z\":{},\"z_outside_mean\":{},"
      "\"I\":{},\"I_per_period\":{},\"window_periods\":{},"
      "\"monitors\":{{\"max_overlap\":{{{}}},\"max_spring_strain\":{},\"containment_activations\":{},"
      "\"max_grains_outside\":{},\"max_tunnelling\":{},\"mean_tunnelling\":{},\"max_below_bottom\":{},"
      "\"max_folded_grains\":{},\"energy_residual\":{},\"neighbour_builds\":{}}},\"profile_s\":{{{}}}}}",
      JsonString(scene.name), StatusName(r.status), JsonString(r.reason), r.fail_step, r.steps, r.settle_steps,
      JsonNumber(r.dt), JsonNumber(r.wall_s), JsonNumber(r.timed_wall_s), JsonNumber(r.sub_particle_steps_per_s),
      scene.grains.count * (scene.grains.shape == GrainShape::kPoeschel ? 5 : 1), r.seed, HashToHex(r.state_hash),
      JsonNumber(r.final_kinetic_energy), JsonNumber(r.delta_z_mean), JsonNumber(r.delta_z_sem),
      JsonNumber(r.initial_delta_z), JsonNumber(r.z_outside_mean), JsonNumber(r.I), JsonNumber(r.I_per_period),
      r.window_periods, overlap, JsonNumber(m.max_spring_strain), m.containment_activations, m.max_grains_outside,
      m.max_tunnelling, JsonNumber(m.mean_tunnelling), m.max_below_bottom, m.max_folded_grains,
      JsonNumber(m.energy_residual), m.neighbour_builds, profile);
}

}  // namespace vibrobed::app
