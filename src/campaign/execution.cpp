#include "execution.hpp"

#include <algorithm>
#include <boost/mpi/collectives.hpp>
#include <boost/mpi/status.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include "adaptive.hpp"
#include "case_table.hpp"
#include "collective.hpp"
#include "signals.hpp"
#include "test_pause.hpp"
#include "vibrobed/campaign/build_info.hpp"
#include "vibrobed/core/case_runner.hpp"

namespace vibrobed::campaign {
namespace mpi = boost::mpi;

namespace {

constexpr int kTagAssign = 1;  // master -> worker: case id, attempt row
constexpr int kTagStop = 2;    // master -> worker: wind down the running case
constexpr int kTagExit = 3;    // master -> worker: no more cases
constexpr int kTagDone = 4;    // worker -> master: case id, status

}  // namespace

Execution::Execution(const mpi::communicator& comm, const CampaignContext& ctx, archive::Archive& archive,
                     std::int64_t run_row, std::int64_t first_attempt, const RunnerOptions& options)
    : run_start_unix(UnixTime()),
      comm_(comm),
      ctx_(ctx),
      archive_(archive),
      run_row_(run_row),
      next_attempt_(first_attempt),
      options_(options),
      host_(HostName()) {}

int Execution::Run(std::vector<std::int64_t> todo) {
  // Longest first, ties by case id so every rank count schedules alike.
  std::stable_sort(todo.begin(), todo.end(), [this](std::int64_t a, std::int64_t b) {
    return ctx_.cost[static_cast<std::size_t>(a)] > ctx_.cost[static_cast<std::size_t>(b)];
  });
  progress_.emplace(ctx_.cost, todo, options_.progress_interval_s, comm_.size() == 1 ? 1 : comm_.size() - 1);
  if (comm_.size() == 1) {
    RunSerial(todo);
  } else if (comm_.rank() == 0) {
    RunMaster(todo);
  } else {
    RunWorker();
  }
  return Finalise();
}

void Execution::RunSerial(const std::vector<std::int64_t>& todo) {
  for (std::int64_t c : todo) {
    if (StopSignalled()) break;
    progress_->set_running(1);
    progress_->Start(c);
    progress_->Report(false);
    const CaseStatus s = RunOne(c, next_attempt_++, false);
    progress_->set_running(0);
    progress_->Count(c, s);
  }
  progress_->Report(true);
}

void Execution::RunMaster(const std::vector<std::int64_t>& todo) {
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
      progress_->Start(todo[next]);
      active[worker] = todo[next];
      ++next;
    }
    if (next != dispatched_before) busy_s_ += ThreadCpuSeconds() - dispatch_start;
    progress_->set_running(active.size());
    if (active.empty() && (stopping || next >= todo.size())) break;
    const double probe_start = ThreadCpuSeconds();
    if (auto st = comm_.iprobe(mpi::any_source, kTagDone)) {
      std::int64_t msg[2];
      comm_.recv(st->source(), kTagDone, msg, 2);
      active.erase(st->source());
      idle.push_back(st->source());
      progress_->Count(msg[0], static_cast<CaseStatus>(msg[1]));
      busy_s_ += ThreadCpuSeconds() - probe_start;
      continue;
    }
    if (Since(last_report) >= options_.progress_interval_s) {
      progress_->Report(false);
      last_report = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(options_.poll_sleep_s));
  }
  for (int r = 1; r < comm_.size(); ++r) comm_.send(r, kTagExit);
  const std::size_t total = progress_->total();
  progress_->Report(true);
  std::fprintf(stderr,
               "vibrobed: master CPU %.3f s in total (polling included), %.4f s handling cases (%.1f us per case)\n",
               ThreadCpuSeconds(), busy_s_, total ? 1e6 * busy_s_ / static_cast<double>(total) : 0.0);
}

void Execution::RunWorker() {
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

CaseStatus Execution::RunOne(std::int64_t case_id, std::int64_t attempt_row, bool worker) {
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
    hooks.progress = [&](std::string_view stage, double fraction) { progress_->ReportCase(case_id, stage, fraction); };
  }
  CaseResult result;
  try {
    SceneDef scene = BuildCaseScene(ctx_.def, ctx_.table.cases[static_cast<std::size_t>(case_id)], ctx_.rerun_set);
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
  if (options_.case_committed) options_.case_committed(archive_.layout(), result);
  return result.status;
}

int Execution::Finalise() {
  const auto finalise_start = Clock::now();
  comm_.barrier();
  archive_.Flush();  // collective: makes every rank's raw writes visible
  comm_.barrier();
  int code = kExitDone;
  if (comm_.rank() == 0) {
    const archive::CaseSummary summary = archive_.ReadSummary();
    std::vector<archive::Aggregate> aggregates = archive::ComputeAggregates(summary, archive_.layout().grid_points);
    MarkTargetsMissed(aggregates, archive_.ReadAdaptive());
    archive_.WriteAggregates(aggregates);
    TestPause("finalise");
    const bool incomplete = std::any_of(summary.status.begin(), summary.status.end(), [](int s) {
      return s == static_cast<int>(CaseStatus::kPending) || s == static_cast<int>(CaseStatus::kRunning);
    });
    const bool any_failed = std::any_of(summary.status.begin(), summary.status.end(),
                                        [](int s) { return s == static_cast<int>(CaseStatus::kFailed); });
    code = incomplete ? (StopSignalled() ? kExitResumable : kExitInternal)
                      : (any_failed ? options_.failed_exit_code : kExitDone);
    if (incomplete && !StopSignalled()) code = kExitResumable;
    archive::RunRecord run;
    run.kind = kind;
    run.command = options_.command_line;
    run.start_time = run_start_unix;
    run.end_time = UnixTime();
    run.ranks = comm_.size();
    run.git_commit = CurrentBuildInfo(false).git_commit;
    run.exit_code = code;
    run.setup_s = setup_s;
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

namespace {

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
  execution.kind = kind;
  execution.setup_s = Since(invoked);
  return execution.Run(todo);
}

}  // namespace

int Execute(const mpi::communicator& comm, const CampaignContext& ctx, archive::Archive& archive,
            const std::vector<std::int64_t>& todo, const std::string& kind, const RunnerOptions& options,
            Clock::time_point invoked) {
  return OrAbort(comm, [&] { return ExecuteOnce(comm, ctx, archive, todo, kind, options, invoked); });
}

}  // namespace vibrobed::campaign
