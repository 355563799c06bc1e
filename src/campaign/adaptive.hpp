// Adaptive replicas (docs/STATISTICS.md 3): the rule that decides, between
// rounds and from completed cases only, which grid points get more replicas.
// Pure functions of the archive's contents, so every rank count and every
// resumed campaign takes the same decisions.
#pragma once

#include <cstdint>
#include <vector>

#include "vibrobed/archive/archive.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::campaign {

// Rows of /adaptive: the first decision plus one per batch up to max_replicas.
int AdaptiveRounds(const scene::AdaptiveDef& a);

// One round's decisions from the aggregates of the completed cases.
std::vector<archive::AdaptiveDecision> DecideRound(const scene::AdaptiveDef& a,
                                                   const std::vector<archive::Aggregate>& aggregates);

// The replicas each grid point should have requested: from the latest decided
// round, or min_replicas before any decision.
std::vector<int> RequestedReplicas(const scene::AdaptiveDef& a,
                                   const std::vector<std::vector<archive::AdaptiveDecision>>& rounds,
                                   std::int64_t grid_points);

// Index of the first round with no decision yet (rounds.size() when all are decided).
int NextRound(const std::vector<std::vector<archive::AdaptiveDecision>>& rounds);

// Marks grid points whose last decision stopped above the target (max_replicas
// or the failure limit) with kAggregateTargetMissed.
void MarkTargetsMissed(std::vector<archive::Aggregate>& aggregates,
                       const std::vector<std::vector<archive::AdaptiveDecision>>& rounds);

}  // namespace vibrobed::campaign
