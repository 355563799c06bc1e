// Aggregates per grid point over the replicas that finished.
#include <cstddef>
#include <vector>

#include "vibrobed/archive/archive.hpp"
#include "vibrobed/core/measure/statistics.hpp"

namespace vibrobed::archive {

std::vector<Aggregate> ComputeAggregates(const CaseSummary& s, std::int64_t grid_points) {
  std::vector<Aggregate> out(static_cast<std::size_t>(grid_points));
  std::vector<std::vector<double>> dz(out.size()), flux(out.size());
  std::vector<int> done(out.size(), 0), failed(out.size(), 0);
  for (std::size_t c = 0; c < s.status.size(); ++c) {
    const auto g = static_cast<std::size_t>(s.grid_index[c]);
    if (g >= out.size()) continue;
    if (s.status[c] == static_cast<int>(CaseStatus::kDone)) {
      ++done[g];
      dz[g].push_back(s.delta_z_mean[c]);
      flux[g].push_back(s.I[c]);
    } else if (s.status[c] == static_cast<int>(CaseStatus::kFailed)) {
      ++failed[g];
    }
  }
  for (std::size_t g = 0; g < out.size(); ++g) {
    const SampleStats a = Describe(dz[g]);
    const SampleStats b = Describe(flux[g]);
    out[g] = {a.mean, a.sd, a.sem, a.n, b.mean, b.sd, b.sem, b.n, done[g], failed[g]};
  }
  return out;
}

}  // namespace vibrobed::archive
