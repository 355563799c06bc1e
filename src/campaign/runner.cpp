// The three commands, sweep, resume and rerun: each decides which cases to run
// and hands them to one Execution (execution.hpp). run --out is the sweep of a
// one-case campaign. A bad campaign, scene, archive or selection is reported
// once, by rank 0, as exit code 2.
#include "vibrobed/campaign/runner.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "archive_lock.hpp"
#include "creation_stop.hpp"
#include "campaign_plan.hpp"
#include "collective.hpp"
#include "execution.hpp"
#include "open_archive.hpp"
#include "rerun_overrides.hpp"
#include "runner_steps.hpp"
#include "signals.hpp"
#include "test_pause.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/campaign/axis_text.hpp"
#include "vibrobed/campaign/build_info.hpp"
#include "vibrobed/campaign/output_path.hpp"
#include "where_filter.hpp"

namespace vibrobed::campaign {
namespace mpi = boost::mpi;
namespace fs = std::filesystem;

namespace {

template <typename F>
int Guarded(const mpi::communicator& comm, F&& body) {
  try {
    return body();
  } catch (const scene::InputError& e) {
    if (comm.rank() == 0) std::fprintf(stderr, "vibrobed: %s\n", e.what());
    return kExitBadInput;
  } catch (const archive::ArchiveError& e) {
    if (comm.rank() == 0) std::fprintf(stderr, "vibrobed: %s\n", e.what());
    return kExitBadInput;
  } catch (const WhereError& e) {
    if (comm.rank() == 0) std::fprintf(stderr, "vibrobed: %s\n", e.what());
    return kExitBadInput;
  }
}

std::string ExistsError(const std::string& path) {
  return "archive '" + path + "' already exists: continue it with 'vibrobed resume " + path +
         "', rerun cases with 'vibrobed rerun', or remove it";
}

// The sweep's checks of its output before the lock: empty, too long, a leftover
// .partial that is not a file, an existing archive, no room.
std::string CheckSweepTarget(const std::string& path, const CampaignContext& ctx) {
  std::error_code ec;
  if (std::string error = CheckOutputPath(path); !error.empty()) return error;
  if (fs::exists(path, ec)) return ExistsError(path);
  return CheckWritableTarget(path, EstimatedArchiveBytes(ctx.layout));
}

// Rerun's selection and overrides against the archive's campaign: "" or the
// reason (a bad --where throws WhereError).
std::string CheckRerunSelection(const RerunSelection& selection, const std::string& archive_path, CampaignContext& c,
                                std::optional<WhereFilter>& where, bool& physics) {
  if (!selection.where.empty()) {
    where.emplace(selection.where, CampaignWhereVocabulary(c.layout.axis_keys, AxisValueTexts(c.def)));
  }
  for (std::int64_t id : selection.case_ids) {
    if (id < 0 || id >= c.layout.cases) {
      return "case id " + std::to_string(id) + " is not in the archive '" + archive_path + "' (0.." +
             std::to_string(c.layout.cases - 1) + ")";
    }
  }
  physics = PrepareRerunOverrides(c, selection.set, selection.allow_physics_change, c.layout.cases > 0 ? 0 : -1);
  return "";
}

template <typename F>
std::string Refusal(F&& check) {
  try {
    return check();
  } catch (const std::exception& e) {
    return e.what();
  }
}

// Collective: creates the archive of `def` at `path` under its lock and runs
// every case that is not held in reserve.
int SweepInto(const mpi::communicator& comm, const scene::CampaignDef& def, const std::string& path,
              const RunnerOptions& options, const std::string& kind, Clock::time_point invoked) {
  InstallStopSignals();
  const CampaignContext ctx = PlanCampaign(def);
  ArchiveLock lock;
  std::string error;
  if (comm.rank() == 0) {
    std::error_code ec;
    error = CheckSweepTarget(path, ctx);
    if (error.empty() && lock.AcquireForCreate(path, error)) {
      if (fs::exists(path, ec)) {  // finished by another sweep that held the lock until now
        error = ExistsError(path);
      } else {
        fs::remove(path + ".partial", ec);  // left by a sweep killed during creation
      }
    }
  }
  if (!AgreeOk(comm, error)) return kExitBadInput;

  const BuildInfo build = CurrentBuildInfo(true);
  archive::Provenance prov{def.name,       def.text,          def.scene_text,     build.git_commit, build.git_dirty,
                           build.compiler, build.mpi_version, build.hdf5_version, def.seed};
  const std::string partial = path + ".partial";
  OrAbort(comm, [&] {
    archive::Archive created =
        archive::Archive::Create(partial, comm, ctx.layout, prov, ctx.plans, ctx.table.grid_params);
    TestPause("create");
    created.Close();
    comm.barrier();
    if (comm.rank() == 0) {
      std::string lock_error;  // the file's own lock, before it gets its name: it travels with the inode
      if (!lock.AcquireFile(partial, path, lock_error)) throw archive::ArchiveError(lock_error);
      fs::rename(partial, path);
    }
    comm.barrier();
  });
  if (StoppedDuringCreation(comm, path)) return kExitResumable;
  archive::Archive archive = archive::Archive::Open(path, comm);
  std::vector<std::int64_t> todo;
  for (std::size_t c = 0; c < ctx.plans.size(); ++c) {
    if (!ctx.plans[c].reserved) todo.push_back(static_cast<std::int64_t>(c));
  }
  const int code = Execute(comm, ctx, archive, todo, kind, options, invoked);
  return ContinueAdaptive(comm, ctx, path, options, code);
}

std::string PreflightInto(const scene::CampaignDef& def, const std::string& path) {
  const CampaignContext ctx = PlanCampaign(def);
  std::string error = CheckSweepTarget(path, ctx);
  ArchiveLock lock;  // held by another sweep: refused here too; released on return
  if (error.empty()) lock.AcquireForCreate(path, error);
  return error;
}

}  // namespace

int Sweep(const mpi::communicator& comm, const std::string& campaign_file, const std::optional<std::string>& out,
          const RunnerOptions& options) {
  const auto invoked = Clock::now();
  return Guarded(comm, [&]() -> int {
    const scene::CampaignDef def = scene::LoadCampaign(campaign_file);
    return SweepInto(comm, def, out.value_or(def.output), options, "sweep", invoked);
  });
}

int Sweep(const mpi::communicator& comm, const scene::CampaignDef& def, const std::string& out,
          const RunnerOptions& options, const std::string& kind) {
  const auto invoked = Clock::now();
  return Guarded(comm, [&]() -> int { return SweepInto(comm, def, out, options, kind, invoked); });
}

int Resume(const mpi::communicator& comm, const std::string& archive_path, const RunnerOptions& options) {
  const auto invoked = Clock::now();
  return Guarded(comm, [&]() -> int {
    InstallStopSignals();
    ArchiveLock lock;
    std::optional<archive::Archive> archive;
    std::optional<CampaignContext> ctx;
    if (!OpenCampaignArchive(comm, archive_path, lock, archive, ctx)) return kExitBadInput;
    RequestDecidedReplicas(comm, *ctx, *archive);
    const std::vector<std::int64_t> todo = UnfinishedCasesRepaired(comm, *archive);
    const int code = Execute(comm, *ctx, *archive, todo, "resume", options, invoked);
    return ContinueAdaptive(comm, *ctx, archive_path, options, code);
  });
}

int Rerun(const mpi::communicator& comm, const std::string& archive_path, const RerunSelection& selection,
          const RunnerOptions& options) {
  const auto invoked = Clock::now();
  return Guarded(comm, [&]() -> int {
    InstallStopSignals();
    ArchiveLock lock;
    std::optional<archive::Archive> archive;
    std::optional<CampaignContext> ctx;
    std::optional<WhereFilter> where;
    std::vector<std::int64_t> corrupt;
    bool physics = false;
    // The selection and the overrides are checked before the archive is locked
    // or opened for writing: a refused rerun leaves no trace.
    auto check = [&](CampaignContext& c) {
      return CheckRerunSelection(selection, archive_path, c, where, physics);
    };
    if (!OpenCampaignArchive(comm, archive_path, lock, archive, ctx, check, selection.corrupt ? &corrupt : nullptr)) {
      return kExitBadInput;
    }
    const archive::CaseSummary summary = archive->ReadSummary();
    std::vector<std::int64_t> todo;
    for (std::size_t c = 0; c < summary.status.size(); ++c) {
      const auto id = static_cast<std::int64_t>(c);
      bool take = std::find(selection.case_ids.begin(), selection.case_ids.end(), id) != selection.case_ids.end();
      if (std::find(corrupt.begin(), corrupt.end(), id) != corrupt.end()) take = true;
      if (std::find(corrupt.begin(), corrupt.end(), id) != corrupt.end()) take = true;
      if (selection.failed && summary.status[c] == static_cast<int>(CaseStatus::kFailed)) take = true;
      if (where) {
        const archive::CasePlan& plan = ctx->plans[c];
        if (where->Matches(CaseWhereVariables(ctx->layout.axis_keys, plan.params, plan.gamma, plan.omega, plan.dc,
                                              plan.replica, id, summary.status[c]))) {
          take = true;
        }
      }
      if (take && summary.status[c] != static_cast<int>(CaseStatus::kReserved)) todo.push_back(id);
    }
    if (todo.empty()) {
      if (comm.rank() == 0) std::fprintf(stderr, "vibrobed: rerun: no case matches; nothing to do\n");
      return kExitDone;
    }
    comm.barrier();
    if (comm.rank() == 0)
      OrAbort(comm, [&] {
        for (std::int64_t id : todo) archive->WriteModified(id, physics);
        // The earlier attempts of these cases are superseded; their rows get overwritten.
        const std::vector<std::int64_t> ids = archive->ReadAttemptCaseIds();
        const std::vector<int> outcomes = archive->ReadAttemptOutcomes();
        for (std::size_t k = 0; k < ids.size(); ++k) {
          if (ids[k] >= 0 && outcomes[k] == static_cast<int>(CaseStatus::kDone) &&
              std::find(todo.begin(), todo.end(), ids[k]) != todo.end()) {
            archive->WriteAttemptOutcome(static_cast<std::int64_t>(k), kAttemptSuperseded, "superseded by a rerun");
          }
        }
        for (std::int64_t id : todo) archive->WriteStatus(id, CaseStatus::kPending, "queued for rerun");
        RepairAttempts(*archive);
      });
    comm.barrier();
    return Execute(comm, *ctx, *archive, todo, "rerun", options, invoked);
  });
}

std::string PreflightSweep(const std::string& campaign_file, const std::optional<std::string>& out) {
  return Refusal([&] {
    const scene::CampaignDef def = scene::LoadCampaign(campaign_file);
    return PreflightInto(def, out.value_or(def.output));
  });
}

std::string PreflightSweep(const scene::CampaignDef& def, const std::string& out) {
  return Refusal([&] { return PreflightInto(def, out); });
}

std::string PreflightResume(const std::string& archive_path) {
  return Refusal([&] { return CheckCampaignArchive(archive_path); });
}

std::string PreflightRerun(const std::string& archive_path, const RerunSelection& selection) {
  return Refusal([&] {
    std::optional<WhereFilter> where;
    bool physics = false;
    return CheckCampaignArchive(archive_path, [&](CampaignContext& c) {
      return CheckRerunSelection(selection, archive_path, c, where, physics);
    });
  });
}

}  // namespace vibrobed::campaign
