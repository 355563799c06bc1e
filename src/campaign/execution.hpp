// One invocation of sweep, resume or rerun: runs the `todo` cases over all
// ranks, then finalises the archive. Rank 0 is the master that hands out cases
// longest first, the other ranks are workers; with one rank, rank 0 runs every
// case itself. Each case commits its rows, then its attempt, then its status.
#pragma once

#include <boost/mpi/communicator.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "campaign_plan.hpp"
#include "progress.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/campaign/runner.hpp"

namespace vibrobed::campaign {

// Outcomes of an attempt row besides the case statuses (docs/ARCHIVE.md).
inline constexpr int kAttemptInterrupted = 0;
inline constexpr int kAttemptSuperseded = 4;

// Collective: reserves the invocation's run and attempt rows, records the run,
// runs `todo` and returns the exit code. An error on one rank aborts the job.
int Execute(const boost::mpi::communicator& comm, const CampaignContext& ctx, archive::Archive& archive,
            const std::vector<std::int64_t>& todo, const std::string& kind, const RunnerOptions& options,
            Clock::time_point invoked);

class Execution {
 public:
  Execution(const boost::mpi::communicator& comm, const CampaignContext& ctx, archive::Archive& archive,
            std::int64_t run_row, std::int64_t first_attempt, const RunnerOptions& options);

  // Collective. Returns the exit code.
  int Run(std::vector<std::int64_t> todo);

  // Recorded in the run's row of /runs.
  std::string kind = "sweep";
  double run_start_unix;
  double setup_s = 0.0;

 private:
  void RunSerial(const std::vector<std::int64_t>& todo);
  void RunMaster(const std::vector<std::int64_t>& todo);
  void RunWorker();
  // Runs one case and commits it: rows, then the attempt's outcome, then the status.
  CaseStatus RunOne(std::int64_t case_id, std::int64_t attempt_row, bool worker);
  int Finalise();

  const boost::mpi::communicator& comm_;
  const CampaignContext& ctx_;
  archive::Archive& archive_;
  std::int64_t run_row_;
  std::int64_t next_attempt_;
  const RunnerOptions& options_;
  std::string host_;
  std::optional<Progress> progress_;
  bool stop_message_ = false;
  double busy_s_ = 0.0;
};

}  // namespace vibrobed::campaign
