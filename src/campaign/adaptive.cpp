#include "adaptive.hpp"

#include <algorithm>
#include <cmath>

namespace vibrobed::campaign {
namespace {
using archive::AdaptiveOutcome;

bool Decided(const std::vector<archive::AdaptiveDecision>& round) {
  return !round.empty() && round.front().decision != static_cast<int>(AdaptiveOutcome::kNotReached);
}

// Met when the sem is known and at or below the target.
bool AtMost(double sem, double target) { return std::isfinite(sem) && sem <= target; }

}  // namespace

int AdaptiveRounds(const scene::AdaptiveDef& a) {
  return 1 + (a.max_replicas - a.min_replicas + a.batch - 1) / a.batch;
}

std::vector<archive::AdaptiveDecision> DecideRound(const scene::AdaptiveDef& a,
                                                   const std::vector<archive::Aggregate>& aggregates) {
  std::vector<archive::AdaptiveDecision> out(aggregates.size());
  for (std::size_t g = 0; g < aggregates.size(); ++g) {
    const archive::Aggregate& agg = aggregates[g];
    archive::AdaptiveDecision& d = out[g];
    d.requested = agg.requested;
    d.done = agg.done;
    d.failed = agg.failed;
    d.delta_z_sem = agg.delta_z_sem;
    d.I_sem = agg.I_sem;
    const bool met = agg.done >= a.min_replicas && AtMost(agg.delta_z_sem, a.target_sem_delta_z) &&
                     (a.target_sem_I <= 0.0 || AtMost(agg.I_sem, a.target_sem_I));
    if (agg.failed >= a.max_failures) {
      d.decision = static_cast<int>(AdaptiveOutcome::kFailureLimit);
    } else if (met) {
      d.decision = static_cast<int>(AdaptiveOutcome::kTargetMet);
    } else if (agg.requested >= a.max_replicas) {
      d.decision = static_cast<int>(AdaptiveOutcome::kMaxReplicas);
    } else {
      d.decision = static_cast<int>(AdaptiveOutcome::kMore);
      d.requested = std::min(a.max_replicas, agg.requested + a.batch);
    }
  }
  return out;
}

std::vector<int> RequestedReplicas(const scene::AdaptiveDef& a,
                                   const std::vector<std::vector<archive::AdaptiveDecision>>& rounds,
                                   std::int64_t grid_points) {
  std::vector<int> requested(static_cast<std::size_t>(grid_points), a.min_replicas);
  for (const auto& round : rounds) {
    if (!Decided(round)) break;
    for (std::size_t g = 0; g < requested.size() && g < round.size(); ++g) requested[g] = round[g].requested;
  }
  return requested;
}

int NextRound(const std::vector<std::vector<archive::AdaptiveDecision>>& rounds) {
  int r = 0;
  while (r < static_cast<int>(rounds.size()) && Decided(rounds[static_cast<std::size_t>(r)])) ++r;
  return r;
}

void MarkTargetsMissed(std::vector<archive::Aggregate>& aggregates,
                       const std::vector<std::vector<archive::AdaptiveDecision>>& rounds) {
  const int last = NextRound(rounds) - 1;
  if (last < 0) return;
  const auto& round = rounds[static_cast<std::size_t>(last)];
  for (std::size_t g = 0; g < aggregates.size() && g < round.size(); ++g) {
    if (round[g].decision == static_cast<int>(AdaptiveOutcome::kMaxReplicas) ||
        round[g].decision == static_cast<int>(AdaptiveOutcome::kFailureLimit)) {
      aggregates[g].flags |= archive::kAggregateTargetMissed;
    }
  }
}

}  // namespace vibrobed::campaign
