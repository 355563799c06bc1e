#include "vibrobed/campaign/runner.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/statvfs.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <boost/mpi/collectives.hpp>
#include <boost/mpi/status.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <thread>

#include "vibrobed/archive/archive.hpp"
#include "vibrobed/campaign/build_info.hpp"
#include "vibrobed/campaign/case_table.hpp"
#include "vibrobed/campaign/signals.hpp"
#include "vibrobed/campaign/test_pause.hpp"
#include "vibrobed/campaign/where_filter.hpp"
#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/measure/flow_tracker.hpp"
#include "vibrobed/core/scene_checks.hpp"

namespace vibrobed::campaign {
namespace mpi = boost::mpi;
namespace fs = std::filesystem;

namespace {

constexpr int kTagAssign = 1;  // master -> worker: case id, attempt row
constexpr int kTagStop = 2;    // master -> worker: wind down the running case
constexpr int kTagExit = 3;    // master -> worker: no more cases
constexpr int kTagDone = 4;    // worker -> master: case id, status
constexpr int kAttemptInterrupted = 0;
constexpr int kAttemptSuperseded = 4;

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// CPU time of the calling thread: the master's own cost, whatever the machine's load.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string FormatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char text[32];
  const long total = std::lround(s);
  std::snprintf(text, sizeof text, "%ldh%02ldm%02lds", total / 3600, (total / 60) % 60, total % 60);
  return total >= 3600 ? text : text + 3;
}

// Everything a rank needs to run cases of a campaign.
struct CampaignContext {
  scene::CampaignDef def;
  CaseTable table;
  std::vector<double> cost;  // expected cost per case (0 for cases whose scene fails to build)
  archive::Layout layout;
  std::vector<archive::CasePlan> plans;
};

CampaignContext PlanCampaign(const scene::CampaignDef& def) {
  CampaignContext ctx;
  ctx.def = def;
  ctx.table = ExpandCases(def);
  const std::size_t n = ctx.table.cases.size();
  ctx.cost.assign(n, 0.0);
  ctx.layout.cases = static_cast<std::int64_t>(n);
  ctx.layout.grid_points = static_cast<std::int64_t>(ctx.table.grid_params.size());
  ctx.layout.replicas = def.replicas;
  for (const auto& axis : def.axes) ctx.layout.axis_keys.push_back(axis.key);
  for (std::size_t c = 0; c < n; ++c) {
    const PlannedCase& pc = ctx.table.cases[c];
    archive::CasePlan plan;
    plan.grid_index = pc.grid_index;
    plan.replica = pc.replica;
    plan.seed = pc.seed;
    plan.params = ctx.table.grid_params[static_cast<std::size_t>(pc.grid_index)];
    plan.gamma = plan.omega = plan.dc = std::nan("");
    try {
      const SceneDef s = BuildCaseScene(def, pc);
      plan.gamma = s.drive.gamma;
      plan.omega = s.drive.omega;
      plan.dc = s.tube.enabled ? s.tube.dc : std::nan("");
      ctx.cost[c] = EstimatedCaseCost(s);
      const int periods = static_cast<int>(std::max(1L, std::lround(s.run.periods)));
      ctx.layout.max_periods = std::max(ctx.layout.max_periods, periods);
      ctx.layout.max_window = std::max(ctx.layout.max_window, periods - std::min(s.run.transient_periods, periods - 1));
      FlowTracker flow(s);
      ctx.layout.flow_nx = std::max(ctx.layout.flow_nx, flow.nx());
      ctx.layout.flow_nz = std::max(ctx.layout.flow_nz, flow.nz());
      const std::int64_t subs =
          static_cast<std::int64_t>(s.grains.count) * (s.grains.shape == GrainShape::kPoeschel ? 5 : 1);
      ctx.layout.sub_particles = std::max(ctx.layout.sub_particles, subs);
      if (s.measure.snapshot_every > 0) {
        const int per = static_cast<int>(std::max<std::size_t>(1, s.measure.snapshot_phases.size()));
        ctx.layout.snapshot_frames =
            std::max(ctx.layout.snapshot_frames, (periods / s.measure.snapshot_every + 1) * per);
      }
    } catch (const std::exception&) {
      // Recorded as a failed case when it runs.
    }
    ctx.plans.push_back(plan);
  }
  ctx.layout.attempt_capacity = static_cast<std::int64_t>(2 * n + 64);
  return ctx;
}

// An advisory lock next to the archive: a second sweep on the same file refuses.
class ArchiveLock {
 public:
  bool Acquire(const std::string& archive_path, std::string& error) {
    const std::string path = archive_path + ".lock";
    fd_ = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      error = "cannot create lock file '" + path + "'";
      return false;
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      error = "archive '" + archive_path + "' is in use by another vibrobed run (lock '" + path + "' is held)";
      ::close(fd_);
      fd_ = -1;
      return false;
    }
    return true;
  }
  ~ArchiveLock() {
    if (fd_ >= 0) ::close(fd_);
  }

 private:
  int fd_ = -1;
};

// Collective: rank 0 decides, everyone learns the verdict.
bool AgreeOk(const mpi::communicator& comm, std::string& error) {
  mpi::broadcast(comm, error, 0);
  if (!error.empty()) {
    if (comm.rank() == 0) std::fprintf(stderr, "vibrobed: %s\n", error.c_str());
    return false;
  }
  return true;
}

std::string CheckWritableTarget(const std::string& path, std::uintmax_t bytes_needed) {
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return "output directory '" + dir.string() + "' does not exist";
  if (::access(dir.c_str(), W_OK) != 0) return "output directory '" + dir.string() + "' is not writable";
  struct statvfs vfs {};
  if (::statvfs(dir.c_str(), &vfs) == 0) {
    const std::uintmax_t free_bytes = static_cast<std::uintmax_t>(vfs.f_bavail) * vfs.f_frsize;
    if (free_bytes < bytes_needed) {
      return "not enough free space in '" + dir.string() + "': the archive needs about " +
             std::to_string(bytes_needed >> 20) + " MiB, " + std::to_string(free_bytes >> 20) + " MiB free";
    }
  }
  return "";
}

std::uintmax_t EstimatedArchiveBytes(const archive::Layout& l) {
  const std::uintmax_t per_case = 8 * (80 + 4 * l.max_periods + 2 * l.max_window + 4 * l.flow_nx * l.flow_nz +
                                       2 * l.snapshot_frames + 4 * l.snapshot_frames * l.sub_particles) +
                                  archive::kReasonLength + archive::kHostLength;
  return (per_case * static_cast<std::uintmax_t>(l.cases) + (1u << 20)) * 11 / 10;
}

// One invocation: runs the `todo` cases over all ranks, then finalises the archive.
class Execution {
 public:
  Execution(const mpi::communicator& comm, const CampaignContext& ctx, archive::Archive& archive, std::int64_t run_row,
            std::int64_t first_attempt, const RunnerOptions& options)
      : comm_(comm),
        ctx_(ctx),
        archive_(archive),
        run_row_(run_row),
        next_attempt_(first_attempt),
        options_(options),
        host_(HostName()) {}

  // Collective. Returns the exit code.
  int Run(std::vector<std::int64_t> todo) {
    // Longest first, ties by case id so every rank count schedules alike.
    std::stable_sort(todo.begin(), todo.end(), [this](std::int64_t a, std::int64_t b) {
      return ctx_.cost[static_cast<std::size_t>(a)] > ctx_.cost[static_cast<std::size_t>(b)];
    });
    start_ = Clock::now();
    total_ = todo.size();
    for (std::int64_t c : todo) remaining_cost_ += ctx_.cost[static_cast<std::size_t>(c)];
    if (comm_.size() == 1) {
      RunSerial(todo);
    } else if (comm_.rank() == 0) {
      RunMaster(todo);
    } else {
      RunWorker();
    }
    return Finalise();
  }

 private:
  void RunSerial(const std::vector<std::int64_t>& todo) {
    for (std::int64_t c : todo) {
      if (StopSignalled()) break;
      running_ = 1;
      Report(false);
      const CaseStatus s = RunOne(c, next_attempt_++, false);
      running_ = 0;
      Count(c, s);
    }
    Report(true);
  }

  void RunMaster(const std::vector<std::int64_t>& todo) {
    std::size_t next = 0;
    std::vector<int> idle;
    for (int r = comm_.size() - 1; r >= 1; --r) idle.push_back(r);
    std::map<int, std::int64_t> active;
    bool stop_sent = false;
    auto last_report = Clock::now() - std::chrono::hours(1);
    while (true) {
      const bool stopping = StopSignalled();
      if (stopping && !stop_sent) {
        for (const auto& [worker, c] : active) comm_.send(worker, kTagStop, c);
        stop_sent = true;
        std::fprintf(stderr, "vibrobed: stop signal %d: no new cases; %zu running get %.0f s to finish\n",
                     StopSignalNumber(), active.size(), options_.grace_s);
      }
      const double dispatch_start = ThreadCpuSeconds();
      const std::size_t dispatched_before = next;
      while (!stopping && !idle.empty() && next < todo.size()) {
        const int worker = idle.back();
        idle.pop_back();
        const std::int64_t msg[2] = {todo[next], next_attempt_++};
        comm_.send(worker, kTagAssign, msg, 2);
        active[worker] = todo[next];
        ++next;
      }
      if (next != dispatched_before) busy_s_ += ThreadCpuSeconds() - dispatch_start;
      running_ = active.size();
      if (active.empty() && (stopping || next >= todo.size())) break;
      const double probe_start = ThreadCpuSeconds();
      if (auto st = comm_.iprobe(mpi::any_source, kTagDone)) {
        std::int64_t msg[2];
        comm_.recv(st->source(), kTagDone, msg, 2);
        active.erase(st->source());
        idle.push_back(st->source());
        Count(msg[0], static_cast<CaseStatus>(msg[1]));
        busy_s_ += ThreadCpuSeconds() - probe_start;
        continue;
      }
      if (Since(last_report) >= options_.progress_interval_s) {
        Report(false);
        last_report = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(options_.poll_sleep_s));
    }
    for (int r = 1; r < comm_.size(); ++r) comm_.send(r, kTagExit);
    Report(true);
    std::fprintf(stderr,
                 "vibrobed: master CPU %.3f s in total (polling included), %.4f s handling cases (%.1f us per case)\n",
                 ThreadCpuSeconds(), busy_s_, total_ ? 1e6 * busy_s_ / static_cast<double>(total_) : 0.0);
  }

  void RunWorker() {
    while (true) {
      if (auto st = comm_.iprobe(0, mpi::any_tag)) {
        if (st->tag() == kTagExit) {
          comm_.recv(0, kTagExit);
          return;
        }
        if (st->tag() == kTagStop) {  // stop for a case that already finished
          std::int64_t c;
          comm_.recv(0, kTagStop, c);
          continue;
        }
        std::int64_t msg[2];
        comm_.recv(0, kTagAssign, msg, 2);
        const CaseStatus s = RunOne(msg[0], msg[1], true);
        const std::int64_t reply[2] = {msg[0], static_cast<std::int64_t>(s)};
        comm_.send(0, kTagDone, reply, 2);
        continue;
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(options_.poll_sleep_s * 5));
    }
  }

  // Runs one case and commits it: rows, then the attempt's outcome, then the status.
  CaseStatus RunOne(std::int64_t case_id, std::int64_t attempt_row, bool worker) {
    const double start = UnixTime();
    auto write_start = Clock::now();
    archive_.WriteRunning(case_id, comm_.rank(), host_, start);
    archive::AttemptRecord attempt{case_id,
                                   static_cast<int>(run_row_),
                                   static_cast<int>(CaseStatus::kRunning),
                                   "",
                                   comm_.rank(),
                                   host_,
                                   start,
                                   std::nan(""),
                                   std::nan(""),
                                   0.0};
    archive_.WriteAttempt(attempt_row, attempt);
    double write_s = Since(write_start);

    std::optional<Clock::time_point> deadline;
    CaseHooks hooks;
    hooks.stop_requested = [&]() {
      bool asked = StopSignalled();
      if (worker && !asked) {
        if (auto st = comm_.iprobe(0, kTagStop)) {
          std::int64_t c;
          comm_.recv(0, kTagStop, c);
          stop_message_ = true;
        }
      }
      asked = asked || stop_message_;
      if (asked && !deadline) {
        deadline =
            Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.grace_s));
      }
      return deadline && Clock::now() >= *deadline;
    };
    if (!worker) {
      hooks.progress = [&](std::string_view stage, double fraction) { ReportCase(case_id, stage, fraction); };
    }
    CaseResult result;
    try {
      SceneDef scene = BuildCaseScene(ctx_.def, ctx_.table.cases[static_cast<std::size_t>(case_id)]);
      if (scene.run.wall_time_limit_s <= 0 && ctx_.def.case_wall_time_limit_s > 0) {
        scene.run.wall_time_limit_s = ctx_.def.case_wall_time_limit_s;
      }
      result = RunCase(scene, hooks);
    } catch (const std::exception& e) {
      result.status = CaseStatus::kFailed;
      result.reason = e.what();
    }
    const double end = UnixTime();
    write_start = Clock::now();
    archive_.WriteResult(case_id, result, comm_.rank(), host_, start, end);
    write_s += Since(write_start);
    const int outcome = result.status == CaseStatus::kPending ? kAttemptInterrupted : static_cast<int>(result.status);
    attempt.outcome = outcome;
    attempt.reason = result.reason;
    attempt.end_time = end;
    attempt.wall_s = end - start;
    attempt.write_s = write_s;  // the last two small writes are not counted
    archive_.WriteAttempt(attempt_row, attempt);
    archive_.WriteStatus(case_id, result.status, result.reason);
    return result.status;
  }

  void Count(std::int64_t case_id, CaseStatus s) {
    if (s == CaseStatus::kDone) ++done_;
    if (s == CaseStatus::kFailed) ++failed_;
    if (s == CaseStatus::kPending) ++interrupted_;
    finished_cost_ += ctx_.cost[static_cast<std::size_t>(case_id)];
  }

  void Report(bool final) {
    const double elapsed = Since(start_);
    const double eta = finished_cost_ > 0 ? elapsed * (remaining_cost_ - finished_cost_) / finished_cost_ : NAN;
    const std::size_t finished = done_ + failed_ + interrupted_;
    std::fprintf(stderr, "vibrobed: %s%zu/%zu done, %zu failed, %zu running, %zu pending%s, elapsed %s, ETA %s\n",
                 final ? "finished: " : "", done_, total_, failed_, running_,
                 total_ - finished - running_ + interrupted_,
                 interrupted_ ? (" (" + std::to_string(interrupted_) + " interrupted)").c_str() : "",
                 FormatDuration(elapsed).c_str(), final ? "0s" : FormatDuration(eta).c_str());
  }

  void ReportCase(std::int64_t case_id, std::string_view stage, double fraction) {
    if (Since(last_case_report_) < options_.progress_interval_s) return;
    last_case_report_ = Clock::now();
    std::fprintf(stderr, "vibrobed: case %lld %.*s %3.0f%% (%zu/%zu done)\n", static_cast<long long>(case_id),
                 static_cast<int>(stage.size()), stage.data(), 100 * fraction, done_ + failed_, total_);
  }

  int Finalise() {
    const auto finalise_start = Clock::now();
    comm_.barrier();
    archive_.Flush();  // collective: makes every rank's raw writes visible
    comm_.barrier();
    int code = kExitDone;
    if (comm_.rank() == 0) {
      const archive::CaseSummary summary = archive_.ReadSummary();
      archive_.WriteAggregates(archive::ComputeAggregates(summary, archive_.layout().grid_points));
      TestPause("finalise");
      const bool incomplete = std::any_of(summary.status.begin(), summary.status.end(), [](int s) {
        return s == static_cast<int>(CaseStatus::kPending) || s == static_cast<int>(CaseStatus::kRunning);
      });
      const bool any_failed = std::any_of(summary.status.begin(), summary.status.end(),
                                          [](int s) { return s == static_cast<int>(CaseStatus::kFailed); });
      code =
          incomplete ? (StopSignalled() ? kExitResumable : kExitInternal) : (any_failed ? kExitSomeFailed : kExitDone);
      if (incomplete && !StopSignalled()) code = kExitResumable;
      archive::RunRecord run;
      run.kind = kind_;
      run.command = options_.command_line;
      run.start_time = run_start_unix_;
      run.end_time = UnixTime();
      run.ranks = comm_.size();
      run.git_commit = CurrentBuildInfo(false).git_commit;
      run.exit_code = code;
      run.setup_s = setup_s_;
      run.scheduler_busy_s = busy_s_;
      run.finalise_s = Since(finalise_start);
      archive_.WriteRun(run_row_, run);
    }
    mpi::broadcast(comm_, code, 0);
    archive_.Flush();
    archive_.Close();
    if (comm_.rank() == 0 && code == kExitResumable) {
      std::fprintf(stderr, "vibrobed: campaign interrupted; continue with: vibrobed resume %s (exit code %d)\n",
                   archive_.path().c_str(), kExitResumable);
    }
    return code;
  }

 public:
  std::string kind_ = "sweep";
  double run_start_unix_ = UnixTime();
  double setup_s_ = 0.0;

 private:
  const mpi::communicator& comm_;
  const CampaignContext& ctx_;
  archive::Archive& archive_;
  std::int64_t run_row_;
  std::int64_t next_attempt_;
  const RunnerOptions& options_;
  std::string host_;
  Clock::time_point start_;
  Clock::time_point last_case_report_ = Clock::now() - std::chrono::hours(1);
  std::size_t total_ = 0, done_ = 0, failed_ = 0, interrupted_ = 0, running_ = 0;
  double remaining_cost_ = 0, finished_cost_ = 0;
  bool stop_message_ = false;
  double busy_s_ = 0.0;
};

// Opens an existing archive for resume or rerun: validated read-only on rank 0
// first, so a foreign or broken file is never opened for writing.
std::optional<archive::Archive> OpenExisting(const mpi::communicator& comm, const std::string& path, ArchiveLock& lock,
                                             std::string& campaign_text, std::string& scene_text,
                                             std::string& campaign_name) {
  std::string error;
  if (comm.rank() == 0) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      error = fs::exists(path + ".partial", ec)
                  ? "archive '" + path + "' was never completed (its creation was interrupted): run the sweep again"
                  : "archive '" + path + "' does not exist";
    } else {
      // Validate before locking, so no lock file is ever made next to a foreign file.
      try {
        archive::Archive probe = archive::Archive::OpenReadOnly(path);
        campaign_text = probe.ReadString("provenance/campaign_text");
        scene_text = probe.ReadString("provenance/scene_text");
        campaign_name = probe.RootAttribute("campaign_name");
      } catch (const std::exception& e) {
        error = e.what();
      }
      if (error.empty()) lock.Acquire(path, error);
    }
  }
  if (!AgreeOk(comm, error)) return std::nullopt;
  mpi::broadcast(comm, campaign_text, 0);
  mpi::broadcast(comm, scene_text, 0);
  mpi::broadcast(comm, campaign_name, 0);
  return archive::Archive::Open(path, comm);
}

std::optional<CampaignContext> ContextFromArchive(const mpi::communicator& comm, const std::string& path,
                                                  const std::string& campaign_text, const std::string& scene_text,
                                                  const archive::Archive& archive) {
  std::string error;
  std::optional<CampaignContext> ctx;
  try {
    const scene::CampaignDef def = scene::ParseCampaign(campaign_text, path + ":/provenance/campaign_text", scene_text);
    ctx = PlanCampaign(def);
    if (ctx->layout.cases != archive.layout().cases || ctx->layout.axis_keys != archive.layout().axis_keys) {
      error = "archive '" + path + "' does not match its own campaign text (" + std::to_string(archive.layout().cases) +
              " cases in the file, " + std::to_string(ctx->layout.cases) + " from the campaign)";
    }
  } catch (const std::exception& e) {
    error = std::string("archive '") + path + "': its campaign no longer parses: " + e.what();
  }
  if (comm.rank() != 0) error.clear();
  if (!AgreeOk(comm, error)) return std::nullopt;
  return ctx;
}

// Resume and rerun: the archive, validated and opened, and its own campaign re-planned.
bool OpenCampaignArchive(const mpi::communicator& comm, const std::string& path, ArchiveLock& lock,
                         std::optional<archive::Archive>& archive, std::optional<CampaignContext>& ctx) {
  std::string campaign_text, scene_text, name;
  archive = OpenExisting(comm, path, lock, campaign_text, scene_text, name);
  if (!archive) return false;
  ctx = ContextFromArchive(comm, path, campaign_text, scene_text, *archive);
  return ctx.has_value();
}

// Attempts left "running" by a killed job, and "done" attempts whose case never
// committed, become interrupted: every case then has at most one done attempt.
void RepairAttempts(archive::Archive& archive) {
  const std::vector<std::int64_t> ids = archive.ReadAttemptCaseIds();
  const std::vector<int> outcomes = archive.ReadAttemptOutcomes();
  const std::vector<int> status = archive.ReadStatus();
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] < 0) continue;
    const int case_status = status[static_cast<std::size_t>(ids[k])];
    const bool stale_running = outcomes[k] == static_cast<int>(CaseStatus::kRunning);
    const bool uncommitted = outcomes[k] == static_cast<int>(CaseStatus::kDone) && case_status != outcomes[k];
    if (stale_running || uncommitted) {
      archive.WriteAttemptOutcome(static_cast<std::int64_t>(k), kAttemptInterrupted, "interrupted (job ended)");
    }
  }
}

int ExecuteOnce(const mpi::communicator& comm, const CampaignContext& ctx, archive::Archive& archive,
                const std::vector<std::int64_t>& todo, const std::string& kind, const RunnerOptions& options,
                Clock::time_point invoked) {
  const std::int64_t run_row = archive.ReserveRows(static_cast<std::int64_t>(todo.size()) + comm.size() + 8);
  const std::int64_t first_attempt = archive.FirstFreeAttempt();
  if (comm.rank() == 0) {
    archive::RunRecord run{
        kind, options.command_line, UnixTime(),   std::nan(""), comm.size(), CurrentBuildInfo(false).git_commit,
        -1,   Since(invoked),       std::nan(""), std::nan("")};
    archive.WriteRun(run_row, run);
    std::fprintf(stderr, "vibrobed: %s of '%s': %zu of %lld cases to run on %d rank(s) -> %s\n", kind.c_str(),
                 ctx.def.name.c_str(), todo.size(), static_cast<long long>(ctx.layout.cases), comm.size(),
                 archive.path().c_str());
  }
  Execution execution(comm, ctx, archive, run_row, first_attempt, options);
  execution.kind_ = kind;
  execution.setup_s_ = Since(invoked);
  return execution.Run(todo);
}

// Runs `body`, a part where an error may strike one rank alone (its own writes,
// rank 0's bookkeeping, a collective step that fails on one rank only, e.g. on a
// full disk). The other ranks would wait for that rank forever, and so would it,
// in the archive's collective close: with more than one rank the job is aborted
// here (exit 1), before anything is unwound; the archive then stands as after a
// kill and resume continues it. A single rank rethrows.
template <typename F>
auto OrAbort(const mpi::communicator& comm, F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const std::exception& e) {
    if (comm.size() == 1) throw;
    std::fprintf(stderr, "vibrobed: rank %d: %s; aborting the job (the archive keeps its committed cases)\n",
                 comm.rank(), e.what());
    std::fflush(stderr);
    comm.abort(kExitInternal);
    throw;  // not reached
  }
}

int Execute(const mpi::communicator& comm, const CampaignContext& ctx, archive::Archive& archive,
            const std::vector<std::int64_t>& todo, const std::string& kind, const RunnerOptions& options,
            Clock::time_point invoked) {
  return OrAbort(comm, [&] { return ExecuteOnce(comm, ctx, archive, todo, kind, options, invoked); });
}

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

}  // namespace

int Sweep(const mpi::communicator& comm, const std::string& campaign_file, const std::optional<std::string>& out,
          const RunnerOptions& options) {
  const auto invoked = Clock::now();
  return Guarded(comm, [&]() -> int {
    InstallStopSignals();
    const scene::CampaignDef def = scene::LoadCampaign(campaign_file);
    const CampaignContext ctx = PlanCampaign(def);
    const std::string path = out.value_or(def.output);
    ArchiveLock lock;
    std::string error;
    if (comm.rank() == 0) {
      std::error_code ec;
      if (fs::exists(path, ec)) {
        error = "archive '" + path + "' already exists: continue it with 'vibrobed resume " + path +
                "', rerun cases with 'vibrobed rerun', or remove it";
      } else {
        error = CheckWritableTarget(path, EstimatedArchiveBytes(ctx.layout));
        if (error.empty() && lock.Acquire(path, error)) {
          if (fs::exists(path, ec)) {  // finished by another sweep that held the lock until now
            error = "archive '" + path + "' already exists: continue it with 'vibrobed resume " + path +
                    "', rerun cases with 'vibrobed rerun', or remove it";
          } else {
            fs::remove(path + ".partial", ec);  // left by a sweep killed during creation
          }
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
      if (comm.rank() == 0) fs::rename(partial, path);
      comm.barrier();
    });
    archive::Archive archive = archive::Archive::Open(path, comm);
    std::vector<std::int64_t> todo(static_cast<std::size_t>(ctx.layout.cases));
    std::iota(todo.begin(), todo.end(), 0);
    return Execute(comm, ctx, archive, todo, "sweep", options, invoked);
  });
}

int Resume(const mpi::communicator& comm, const std::string& archive_path, const RunnerOptions& options) {
  const auto invoked = Clock::now();
  return Guarded(comm, [&]() -> int {
    InstallStopSignals();
    ArchiveLock lock;
    std::optional<archive::Archive> archive;
    std::optional<CampaignContext> ctx;
    if (!OpenCampaignArchive(comm, archive_path, lock, archive, ctx)) return kExitBadInput;
    const std::vector<int> status = archive->ReadStatus();
    std::vector<std::int64_t> todo;
    for (std::size_t c = 0; c < status.size(); ++c) {
      if (status[c] == static_cast<int>(CaseStatus::kPending) || status[c] == static_cast<int>(CaseStatus::kRunning)) {
        todo.push_back(static_cast<std::int64_t>(c));
      }
    }
    comm.barrier();
    if (comm.rank() == 0) OrAbort(comm, [&] { RepairAttempts(*archive); });
    comm.barrier();
    return Execute(comm, *ctx, *archive, todo, "resume", options, invoked);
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
    if (!OpenCampaignArchive(comm, archive_path, lock, archive, ctx)) return kExitBadInput;
    const archive::CaseSummary summary = archive->ReadSummary();
    std::vector<std::string> known = {"gamma", "omega", "dc", "replica", "case", "status"};
    for (const auto& key : ctx->layout.axis_keys) {
      known.push_back(key);
      known.push_back(key.substr(key.rfind('.') + 1));
    }
    std::optional<WhereFilter> where;
    if (!selection.where.empty()) where.emplace(selection.where, known);
    std::vector<std::int64_t> todo;
    std::string error;
    for (std::int64_t id : selection.case_ids) {
      if (id < 0 || id >= ctx->layout.cases) {
        error = "case id " + std::to_string(id) + " is not in the archive (0.." +
                std::to_string(ctx->layout.cases - 1) + ")";
      }
    }
    if (comm.rank() != 0) error.clear();
    if (!AgreeOk(comm, error)) return kExitBadInput;
    for (std::size_t c = 0; c < summary.status.size(); ++c) {
      const auto id = static_cast<std::int64_t>(c);
      bool take = std::find(selection.case_ids.begin(), selection.case_ids.end(), id) != selection.case_ids.end();
      if (selection.failed && summary.status[c] == static_cast<int>(CaseStatus::kFailed)) take = true;
      if (where) {
        CaseVariables v;
        const archive::CasePlan& plan = ctx->plans[c];
        v["gamma"] = plan.gamma;
        v["omega"] = plan.omega;
        v["dc"] = plan.dc;
        v["replica"] = plan.replica;
        v["case"] = static_cast<double>(id);
        v["status"] = summary.status[c];
        for (std::size_t a = 0; a < ctx->layout.axis_keys.size(); ++a) {
          const std::string& key = ctx->layout.axis_keys[a];
          v[key] = plan.params[a];
          v[key.substr(key.rfind('.') + 1)] = plan.params[a];
        }
        if (where->Matches(v)) take = true;
      }
      if (take) todo.push_back(id);
    }
    if (todo.empty()) {
      if (comm.rank() == 0) std::fprintf(stderr, "vibrobed: rerun: no case matches; nothing to do\n");
      return kExitDone;
    }
    comm.barrier();
    if (comm.rank() == 0)
      OrAbort(comm, [&] {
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

}  // namespace vibrobed::campaign
