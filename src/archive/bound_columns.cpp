#include "vibrobed/archive/bound_columns.hpp"

#include <array>
#include <type_traits>

#include "vibrobed/core/profile.hpp"

namespace vibrobed::archive {
namespace {

// A field's value as its dataset stores it: doubles, 8-byte integers as int64
// (the hash as uint64), 4-byte ones as int32 (the stationarity bits too), and
// vectors and arrays of doubles as rows.
template <class T>
auto Stored(const T& v) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<double>(v);
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return v;
  } else if constexpr (std::is_integral_v<T> && sizeof(T) == 8) {
    return static_cast<std::int64_t>(v);
  } else if constexpr (std::is_integral_v<T>) {
    static_assert(sizeof(T) == 4);
    return static_cast<std::int32_t>(v);
  } else {
    return std::span<const double>(v);
  }
}

// The reader of the field at the end of a member path: Bind<&CaseResult::dt>(),
// Bind<&CaseResult::monitors, &CaseMonitors::max_spring_strain>().
template <auto... kPath>
ResultField Bind() {
  return +[](const CaseResult& r) { return Stored((r .* ... .* kPath)); };
}

constexpr std::array<std::string_view, kPairClassCount> kPairClassNames = {"c_c", "c_r", "r_r", "c_v", "r_v", "plate"};

}  // namespace

std::span<const ResultColumn> ResultColumns() {
  using G = SummaryGroup;
  using M = CaseMonitors;
  static const ResultColumn columns[] = {
      {"cases/fail_step", Bind<&CaseResult::fail_step>(), G::kRun},
      {"cases/steps", Bind<&CaseResult::steps>(), G::kRun},
      {"cases/settle_steps", Bind<&CaseResult::settle_steps>(), G::kRun},
      {"cases/dt", Bind<&CaseResult::dt>(), G::kRun},
      {"cases/wall_s", Bind<&CaseResult::wall_s>(), G::kRun},
      {"cases/timed_wall_s", Bind<&CaseResult::timed_wall_s>(), G::kRun},
      {"cases/sub_particle_steps_per_s", Bind<&CaseResult::sub_particle_steps_per_s>(), G::kRun},
      {"cases/state_hash", Bind<&CaseResult::state_hash>(), G::kMeasures},
      {"cases/final_kinetic_energy", Bind<&CaseResult::final_kinetic_energy>(), G::kMeasures},
      // Surface levels.
      {"cases/delta_z_mean", Bind<&CaseResult::delta_z_mean>(), G::kMeasures},
      {"cases/delta_z_sem", Bind<&CaseResult::delta_z_sem>(), G::kMeasures},
      {"cases/delta_z_samples", Bind<&CaseResult::delta_z_samples>()},
      {"cases/delta_z_inefficiency", Bind<&CaseResult::delta_z_inefficiency>(), G::kMeasures},
      {"cases/delta_z_drift_z", Bind<&CaseResult::delta_z_drift_z>(), G::kMeasures},
      {"cases/delta_z_halves_diff", Bind<&CaseResult::delta_z_halves_diff>()},
      {"cases/delta_z_transient", Bind<&CaseResult::delta_z_transient>(), G::kMeasures},
      {"cases/initial_delta_z", Bind<&CaseResult::initial_delta_z>(), G::kMeasures},
      {"cases/z_outside_mean", Bind<&CaseResult::z_outside_mean>(), G::kMeasures},
      {"cases/strobe_time", Bind<&CaseResult::strobe_time>()},
      {"cases/z_inside", Bind<&CaseResult::z_inside>()},
      {"cases/z_outside", Bind<&CaseResult::z_outside>()},
      {"cases/delta_z", Bind<&CaseResult::delta_z>()},
      // Flow.
      {"cases/I", Bind<&CaseResult::I>(), G::kMeasures},
      {"cases/I_per_period", Bind<&CaseResult::I_per_period>(), G::kMeasures},
      {"cases/I_period", Bind<&CaseResult::I_period>()},
      {"cases/gross_period", Bind<&CaseResult::gross_period>()},
      {"cases/I_period_sem", Bind<&CaseResult::I_period_sem>(), G::kMeasures},
      {"cases/I_period_inefficiency", Bind<&CaseResult::I_period_inefficiency>(), G::kMeasures},
      {"cases/I_period_drift_z", Bind<&CaseResult::I_period_drift_z>(), G::kMeasures},
      {"cases/I_period_halves_diff", Bind<&CaseResult::I_period_halves_diff>()},
      {"cases/I_period_transient", Bind<&CaseResult::I_period_transient>(), G::kMeasures},
      {"cases/window_periods", Bind<&CaseResult::window_periods>(), G::kMeasures},
      {"cases/I_noise_floor", Bind<&CaseResult::I_noise_floor>(), G::kMeasures},
      {"cases/I_noise_sd", Bind<&CaseResult::I_noise_sd>(), G::kMeasures},
      {"cases/I_noise_walk", Bind<&CaseResult::I_noise_walk>(), G::kMeasures},
      {"cases/I_noise_plateau", Bind<&CaseResult::I_noise_plateau>(), G::kMeasures},
      // The summary spells the bits out by name ("stationarity").
      {"cases/stationarity_flags", Bind<&CaseResult::stationarity_flags>()},
      {"cases/flow_jx", Bind<&CaseResult::flow_jx>()},
      {"cases/flow_jz", Bind<&CaseResult::flow_jz>()},
      {"cases/displacement_x", Bind<&CaseResult::displacement_x>()},
      {"cases/displacement_z", Bind<&CaseResult::displacement_z>()},
      // Monitors.
      {"cases/max_overlap", Bind<&CaseResult::monitors, &M::max_overlap>(), G::kMonitors, kPairClassNames},
      {"cases/max_spring_strain", Bind<&CaseResult::monitors, &M::max_spring_strain>(), G::kMonitors},
      {"cases/containment_activations", Bind<&CaseResult::monitors, &M::containment_activations>(), G::kMonitors},
      {"cases/max_grains_outside", Bind<&CaseResult::monitors, &M::max_grains_outside>(), G::kMonitors},
      {"cases/max_tunnelling", Bind<&CaseResult::monitors, &M::max_tunnelling>(), G::kMonitors},
      {"cases/mean_tunnelling", Bind<&CaseResult::monitors, &M::mean_tunnelling>(), G::kMonitors},
      {"cases/max_below_bottom", Bind<&CaseResult::monitors, &M::max_below_bottom>(), G::kMonitors},
      {"cases/max_folded_grains", Bind<&CaseResult::monitors, &M::max_folded_grains>(), G::kMonitors},
      {"cases/folded_fraction", Bind<&CaseResult::monitors, &M::folded_fraction>(), G::kMonitors},
      {"cases/containment_per_period", Bind<&CaseResult::monitors, &M::containment_per_period>(), G::kMonitors},
      {"cases/energy_residual", Bind<&CaseResult::monitors, &M::energy_residual>(), G::kMonitors},
      {"cases/neighbour_builds", Bind<&CaseResult::monitors, &M::neighbour_builds>(), G::kMonitors},
      {"cases/profile_s", Bind<&CaseResult::profile, &StepProfile::seconds>(), G::kProfile, kPhaseNames},
  };
  return columns;
}

std::span<const AggregateColumn> AggregateColumns() {
  using A = Aggregate;
  static const AggregateColumn columns[] = {
      {"aggregates/delta_z_mean", &A::delta_z_mean},
      {"aggregates/delta_z_sd", &A::delta_z_sd},
      {"aggregates/delta_z_sem", &A::delta_z_sem},
      {"aggregates/delta_z_n", &A::delta_z_n},
      {"aggregates/I_mean", &A::I_mean},
      {"aggregates/I_sd", &A::I_sd},
      {"aggregates/I_sem", &A::I_sem},
      {"aggregates/I_n", &A::I_n},
      {"aggregates/done", &A::done},
      {"aggregates/failed", &A::failed},
      {"aggregates/requested", &A::requested},
      {"aggregates/failure_fraction", &A::failure_fraction},
      {"aggregates/nonstationary", &A::nonstationary},
      {"aggregates/delta_z_halves_p", &A::delta_z_halves_p},
      {"aggregates/I_halves_p", &A::I_halves_p},
      {"aggregates/memory_slope", &A::memory_slope},
      {"aggregates/memory_slope_se", &A::memory_slope_se},
      {"aggregates/memory_p", &A::memory_p},
      {"aggregates/I_noise_floor_mean", &A::I_noise_floor_mean},
      {"aggregates/I_excess_mean", &A::I_excess_mean},
      {"aggregates/I_excess_sem", &A::I_excess_sem},
      {"aggregates/folded_fraction_mean", &A::folded_fraction_mean},
      {"aggregates/containment_per_period_mean", &A::containment_per_period_mean},
      {"aggregates/flags", &A::flags},
  };
  return columns;
}

std::string_view ColumnKey(std::string_view name) {
  const auto slash = name.find('/');
  return slash == std::string_view::npos ? name : name.substr(slash + 1);
}

}  // namespace vibrobed::archive
