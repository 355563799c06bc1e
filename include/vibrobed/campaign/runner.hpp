// The MPI campaign runner: rank 0 is the master that hands out cases longest
// first, the other ranks are workers running the serial core; with one rank,
// rank 0 runs every case itself. All ranks create and finalise the archive
// together; during the run each worker writes its own case's rows.
#pragma once

#include <boost/mpi/communicator.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed {
struct CaseResult;
}
namespace vibrobed::archive {
struct Layout;
}

namespace vibrobed::campaign {

// Exit codes of run, sweep, resume and rerun (docs/CAMPAIGNS.md).
enum ExitCode : int {
  kExitDone = 0,        // every case done
  kExitInternal = 1,    // unexpected error
  kExitBadInput = 2,    // bad campaign, scene, archive or command line; nothing was changed
  kExitCaseFailed = 3,  // vibrobed run: its one case failed
  kExitSomeFailed = 4,  // the campaign completed, some cases failed (see vibrobed status)
  kExitResumable = 75,  // stopped by SIGTERM/SIGUSR1: resume continues it (EX_TEMPFAIL)
};

struct RunnerOptions {
  std::string command_line;
  double grace_s = 60.0;             // how long running cases may go on after a stop signal
  double progress_interval_s = 2.0;  // seconds between progress lines on stderr
  double poll_sleep_s = 2e-4;        // master and idle workers sleep this long between probes
  // The exit code of a campaign that completed with failed cases: run --out
  // keeps the code of its one case's failure.
  int failed_exit_code = kExitSomeFailed;
  // Called on the rank that ran a case, once its rows are committed: run --out
  // prints its case's summary and writes the XDMF file from the result.
  std::function<void(const archive::Layout&, const CaseResult&)> case_committed;
};

// Which cases a rerun takes.
struct RerunSelection {
  bool failed = false;
  std::vector<std::int64_t> case_ids;
  std::string where;  // e.g. "drive.gamma==7 && omega==3"
  std::vector<std::string> set;  // "section.key=value" overrides (rerun_overrides.hpp)
  bool allow_physics_change = false;
  bool corrupt = false;  // rerun every committed case whose row checksum no longer matches
};

// Sub-particle steps per second of one worker, for plans: the paper's case
// runs at 20 ns per sub-particle step on the reference machine (docs/PERFORMANCE.md).
inline constexpr double kPlanThroughput = 5.0e7;

// sweep --dry-run: prints the plan (cases, grid, replicas, archive size, cost
// and time estimates) and creates nothing. No MPI.
int DryRun(const std::string& campaign_file, const std::optional<std::string>& out);

// Pre-flight checks, no MPI: the refusals of sweep, resume, rerun and extend
// that need no communicator, read-only: nothing is created or changed, the
// archive's lock is only tried (a busy one is refused) and released again.
// "" or the one-line reason. A process started without an MPI launcher (an
// Open MPI singleton) runs them before MPI_Init: a refused command then never
// starts the singleton's orted and progress threads, whose teardown in
// MPI_Finalize races under load (docs/RELIABILITY.md).
std::string PreflightSweep(const std::string& campaign_file, const std::optional<std::string>& out);
// The same for a campaign already parsed, into `out`.
std::string PreflightSweep(const scene::CampaignDef& def, const std::string& out);
std::string PreflightResume(const std::string& archive_path);
std::string PreflightRerun(const std::string& archive_path, const RerunSelection& selection);
std::string PreflightExtend(const std::string& archive_path, const std::string& campaign_file);

int Sweep(const boost::mpi::communicator& comm, const std::string& campaign_file, const std::optional<std::string>& out,
          const RunnerOptions& options);
// A sweep of a campaign already parsed into `out`, recorded in /runs as `kind`:
// vibrobed run --out is the sweep of its command line's one-case campaign.
int Sweep(const boost::mpi::communicator& comm, const scene::CampaignDef& def, const std::string& out,
          const RunnerOptions& options, const std::string& kind);
int Resume(const boost::mpi::communicator& comm, const std::string& archive_path, const RunnerOptions& options);
// Grows the archive to `campaign_file`, which may only add replicas and append
// axis values (scene::CheckExtension), and runs the new cases.
int Extend(const boost::mpi::communicator& comm, const std::string& archive_path, const std::string& campaign_file,
           const RunnerOptions& options);
int Rerun(const boost::mpi::communicator& comm, const std::string& archive_path, const RerunSelection& selection,
          const RunnerOptions& options);

}  // namespace vibrobed::campaign
