// Steps the commands share beyond one Execution: the adaptive rounds
// (adaptive_rounds.cpp).
#pragma once

#include <boost/mpi/communicator.hpp>
#include <string>

#include "campaign_plan.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/campaign/runner.hpp"

namespace vibrobed::campaign {

// Collective. Resume: reserved rows that a recorded decision requested but a
// kill kept from being marked become pending.
void RequestDecidedReplicas(const boost::mpi::communicator& comm, const CampaignContext& ctx,
                            archive::Archive& archive);

// Collective. After an Execution that ended with `code`: the next adaptive
// rounds until every grid point is settled; returns the final exit code. The
// archive at `path` is closed before and after.
int ContinueAdaptive(const boost::mpi::communicator& comm, const CampaignContext& ctx, const std::string& path,
                     const RunnerOptions& options, int code);

}  // namespace vibrobed::campaign
