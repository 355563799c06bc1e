// The rounds of an adaptive campaign: after each Execution, rank 0 decides from
// the completed cases which reserved rows to request next, records the
// decision in /adaptive before it requests anything (so a kill between the two
// is repaired by resume), and every rank runs the requested cases.
#include <boost/mpi/collectives.hpp>
#include <boost/serialization/vector.hpp>
#include <cstdio>

#include "adaptive.hpp"
#include "collective.hpp"
#include "execution.hpp"
#include "runner_steps.hpp"

namespace vibrobed::campaign {
namespace mpi = boost::mpi;

namespace {

// Rank 0: every reserved row below its grid point's requested replicas becomes
// pending; returns those rows.
std::vector<std::int64_t> MarkRequested(const CampaignContext& ctx, archive::Archive& archive,
                                        const std::vector<int>& status, const std::vector<int>& requested) {
  std::vector<std::int64_t> rows;
  for (std::size_t c = 0; c < status.size(); ++c) {
    const archive::CasePlan& plan = ctx.plans[c];
    if (status[c] == static_cast<int>(CaseStatus::kReserved) &&
        plan.replica < requested[static_cast<std::size_t>(plan.grid_index)]) {
      archive.WriteStatus(static_cast<std::int64_t>(c), CaseStatus::kPending, "requested by an adaptive round");
      rows.push_back(static_cast<std::int64_t>(c));
    }
  }
  return rows;
}

}  // namespace

void RequestDecidedReplicas(const mpi::communicator& comm, const CampaignContext& ctx, archive::Archive& archive) {
  if (!ctx.def.adaptive.enabled) return;
  if (comm.rank() == 0) {
    OrAbort(comm, [&] {
      MarkRequested(ctx, archive, archive.ReadStatus(),
                    RequestedReplicas(ctx.def.adaptive, archive.ReadAdaptive(), archive.layout().grid_points));
    });
  }
  archive.Flush();
}

namespace {

// Rank 0: the next round's decision, written, and the rows it requests.
// Empty when every grid point is settled (or no round is left).
std::vector<std::int64_t> DecideNextRound(const CampaignContext& ctx, archive::Archive& archive) {
  const auto rounds = archive.ReadAdaptive();
  const int round = NextRound(rounds);
  if (round >= static_cast<int>(rounds.size())) return {};
  const archive::CaseSummary summary = archive.ReadSummary();
  const std::vector<archive::Aggregate> aggregates = archive::ComputeAggregates(summary, archive.layout().grid_points);
  const std::vector<archive::AdaptiveDecision> decisions = DecideRound(ctx.def.adaptive, aggregates);
  archive.WriteAdaptiveRound(round, decisions);
  int more = 0, met = 0, at_max = 0, failed = 0;
  for (const auto& d : decisions) {
    more += d.decision == static_cast<int>(archive::AdaptiveOutcome::kMore);
    met += d.decision == static_cast<int>(archive::AdaptiveOutcome::kTargetMet);
    at_max += d.decision == static_cast<int>(archive::AdaptiveOutcome::kMaxReplicas);
    failed += d.decision == static_cast<int>(archive::AdaptiveOutcome::kFailureLimit);
  }
  std::vector<int> per_point;
  per_point.reserve(decisions.size());
  for (const auto& d : decisions) per_point.push_back(d.requested);
  std::vector<std::int64_t> requested = MarkRequested(ctx, archive, summary.status, per_point);
  std::fprintf(stderr,
               "vibrobed: adaptive round %d: %d grid point(s) at their sem target, %d get more replicas (%zu cases), "
               "%d stopped at max_replicas %d above the target, %d at the failure limit\n",
               round, met, more, requested.size(), at_max, ctx.def.adaptive.max_replicas, failed);
  return requested;
}

}  // namespace

int ContinueAdaptive(const mpi::communicator& comm, const CampaignContext& ctx, const std::string& path,
                     const RunnerOptions& options, int code) {
  if (!ctx.def.adaptive.enabled) return code;
  while (code == kExitDone || code == options.failed_exit_code) {
    archive::Archive archive = archive::Archive::Open(path, comm);
    std::vector<std::int64_t> requested;
    if (comm.rank() == 0) requested = OrAbort(comm, [&] { return DecideNextRound(ctx, archive); });
    mpi::broadcast(comm, requested, 0);
    archive.Flush();
    if (requested.empty()) {
      if (comm.rank() == 0) {
        OrAbort(comm, [&] {
          std::vector<archive::Aggregate> aggregates =
              archive::ComputeAggregates(archive.ReadSummary(), archive.layout().grid_points);
          MarkTargetsMissed(aggregates, archive.ReadAdaptive());
          archive.WriteAggregates(aggregates);
        });
      }
      archive.Flush();
      archive.Close();
      return code;
    }
    code = Execute(comm, ctx, archive, requested, "adaptive", options, Clock::now());
  }
  return code;
}

}  // namespace vibrobed::campaign
