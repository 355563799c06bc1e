// Aggregates per grid point over the replicas that finished, with the checks
// that say whether to trust them (docs/STATISTICS.md 2).
#include <cmath>
#include <cstddef>
#include <vector>

#include "vibrobed/archive/archive.hpp"
#include "vibrobed/core/measure/stationarity.hpp"
#include "vibrobed/core/measure/statistics.hpp"

namespace vibrobed::archive {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double At(const std::vector<double>& v, std::size_t c) { return c < v.size() ? v[c] : kNaN; }

// Two-sided p of "mean = 0" for independent samples (Student t, n - 1 dof).
double MeanIsZeroP(const std::vector<double>& samples) {
  const SampleStats s = Describe(samples);
  if (s.n < 3 || !std::isfinite(s.sem)) return kNaN;
  if (s.sem == 0.0) return s.mean == 0.0 ? 1.0 : 0.0;
  return StudentTwoSidedP(s.mean / s.sem, s.n - 1);
}

}  // namespace

std::vector<std::string> AggregateFlagNames(int flags) {
  static constexpr const char* kNames[] = {"failures", "drift", "memory", "target_missed", "few_replicas", "modified"};
  std::vector<std::string> names;
  for (int bit = 0; bit < 6; ++bit) {
    if (flags & (1 << bit)) names.emplace_back(kNames[bit]);
  }
  return names;
}

std::vector<Aggregate> ComputeAggregates(const CaseSummary& s, std::int64_t grid_points) {
  const auto n = static_cast<std::size_t>(grid_points);
  std::vector<Aggregate> out(n);
  std::vector<std::vector<double>> dz(n), flux(n), initial(n), dz_halves(n), i_halves(n);
  std::vector<std::vector<double>> floor(n), excess(n), folded(n), contained(n);
  for (std::size_t c = 0; c < s.status.size(); ++c) {
    const auto g = static_cast<std::size_t>(s.grid_index[c]);
    if (g >= n) continue;
    Aggregate& a = out[g];
    if (s.status[c] != static_cast<int>(CaseStatus::kReserved)) ++a.requested;
    if (s.status[c] == static_cast<int>(CaseStatus::kDone)) {
      ++a.done;
      dz[g].push_back(s.delta_z_mean[c]);
      flux[g].push_back(s.I[c]);
      initial[g].push_back(At(s.initial_delta_z, c));
      dz_halves[g].push_back(At(s.delta_z_halves_diff, c));
      i_halves[g].push_back(At(s.I_period_halves_diff, c));
      // NaN (not measured, or an older estimate) is left out by Describe.
      floor[g].push_back(At(s.I_noise_floor, c));
      excess[g].push_back(s.I[c] - At(s.I_noise_floor, c));
      folded[g].push_back(At(s.folded_fraction, c));
      contained[g].push_back(At(s.containment_per_period, c));
      if (c < s.stationarity_flags.size() && s.stationarity_flags[c] > 0) ++a.nonstationary;
      if (c < s.modified.size() && s.modified[c] != 0) a.flags |= kAggregateModified;
    } else if (s.status[c] == static_cast<int>(CaseStatus::kFailed)) {
      ++a.failed;
    }
  }
  for (std::size_t g = 0; g < n; ++g) {
    Aggregate& a = out[g];
    const SampleStats z = Describe(dz[g]);
    const SampleStats i = Describe(flux[g]);
    a.delta_z_mean = z.mean;
    a.delta_z_sd = z.sd;
    a.delta_z_sem = z.sem;
    a.delta_z_n = z.n;
    a.I_mean = i.mean;
    a.I_sd = i.sd;
    a.I_sem = i.sem;
    a.I_n = i.n;
    const SampleStats e = Describe(excess[g]);
    a.I_noise_floor_mean = Describe(floor[g]).mean;
    a.I_excess_mean = e.mean;
    a.I_excess_sem = e.sem;
    a.folded_fraction_mean = Describe(folded[g]).mean;
    a.containment_per_period_mean = Describe(contained[g]).mean;
    a.failure_fraction = a.done + a.failed > 0 ? static_cast<double>(a.failed) / (a.done + a.failed) : kNaN;
    a.delta_z_halves_p = MeanIsZeroP(dz_halves[g]);
    a.I_halves_p = MeanIsZeroP(i_halves[g]);
    const SlopeTest memory = LinearSlope(initial[g], dz[g]);
    a.memory_slope = memory.slope;
    a.memory_slope_se = memory.slope_se;
    a.memory_p = memory.p_value;
    if (a.failure_fraction > kFailureFractionFlag) a.flags |= kAggregateFailures;
    if (a.delta_z_halves_p < kAggregateSignificance || a.I_halves_p < kAggregateSignificance) {
      a.flags |= kAggregateDrift;
    }
    if (a.memory_p < kAggregateSignificance) a.flags |= kAggregateMemory;
    if (a.done < 3) a.flags |= kAggregateFewReplicas;
  }
  return out;
}

}  // namespace vibrobed::archive
