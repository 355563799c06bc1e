#include "progress.hpp"

#include <time.h>  // NOLINT(modernize-deprecated-headers): POSIX clock_gettime is declared here, not in <ctime>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vibrobed::campaign {

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string FormatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char text[48];
  const long total = std::lround(s);
  if (total < 60) {
    std::snprintf(text, sizeof text, "%lds", total);
  } else if (total < 3600) {
    std::snprintf(text, sizeof text, "%ldm%02lds", total / 60, total % 60);
  } else {
    std::snprintf(text, sizeof text, "%ldh%02ldm%02lds", total / 3600, (total / 60) % 60, total % 60);
  }
  return text;
}

double EstimateEta(const EtaInput& in) {
  if (!(in.done_cost > 0) || !(in.done_wall_s >= 0)) return NAN;
  const double seconds_per_cost = in.done_wall_s / in.done_cost;
  double work_s = in.pending_cost * seconds_per_cost, longest_s = 0;
  for (const auto& [cost, elapsed] : in.running) {
    const double left = std::max(0.0, cost * seconds_per_cost - elapsed);
    work_s += left;
    longest_s = std::max(longest_s, left);
  }
  return std::max(work_s / std::max(1, in.workers), longest_s);
}

Progress::Progress(const std::vector<double>& cost, const std::vector<std::int64_t>& todo, double interval_s,
                   int workers)
    : cost_(cost), interval_s_(interval_s), start_(Clock::now()), total_(todo.size()), workers_(std::max(1, workers)) {
  for (std::int64_t c : todo) pending_cost_ += cost_[static_cast<std::size_t>(c)];
}

void Progress::Start(std::int64_t case_id) {
  pending_cost_ -= cost_[static_cast<std::size_t>(case_id)];
  started_.emplace_back(case_id, Clock::now());
}

void Progress::Count(std::int64_t case_id, CaseStatus s) {
  if (s == CaseStatus::kDone) ++done_;
  if (s == CaseStatus::kFailed) ++failed_;
  if (s == CaseStatus::kPending) ++interrupted_;
  const double cost = cost_[static_cast<std::size_t>(case_id)];
  const auto it = std::find_if(started_.begin(), started_.end(), [&](const auto& e) { return e.first == case_id; });
  double wall = NAN;
  if (it != started_.end()) {
    wall = Since(it->second);
    started_.erase(it);
  } else {
    pending_cost_ -= cost;  // counted without Start: no wall time to learn from
  }
  // A failed case stopped early: its rate is used only while nothing is done.
  if (std::isfinite(wall) && s == CaseStatus::kDone) {
    done_cost_ += cost;
    done_wall_s_ += wall;
  } else if (std::isfinite(wall) && s == CaseStatus::kFailed) {
    failed_cost_ += cost;
    failed_wall_s_ += wall;
  }
}

double Progress::Eta() const {
  EtaInput in;
  in.pending_cost = std::max(0.0, pending_cost_);
  for (const auto& [c, t] : started_) in.running.emplace_back(cost_[static_cast<std::size_t>(c)], Since(t));
  in.done_cost = done_cost_ > 0 ? done_cost_ : failed_cost_;
  in.done_wall_s = done_cost_ > 0 ? done_wall_s_ : failed_wall_s_;
  in.workers = workers_;
  return EstimateEta(in);
}

void Progress::Report(bool final) const {
  const double elapsed = Since(start_);
  const std::size_t finished = done_ + failed_ + interrupted_;
  std::fprintf(stderr, "vibrobed: %s%zu/%zu done, %zu failed, %zu running, %zu pending%s, elapsed %s, ETA %s\n",
               final ? "finished: " : "", done_, total_, failed_, running_, total_ - finished - running_ + interrupted_,
               interrupted_ ? (" (" + std::to_string(interrupted_) + " interrupted)").c_str() : "",
               FormatDuration(elapsed).c_str(), final ? "0s" : FormatDuration(Eta()).c_str());
}

void Progress::ReportCase(std::int64_t case_id, std::string_view stage, double fraction) {
  if (Since(last_case_report_) < interval_s_) return;
  last_case_report_ = Clock::now();
  std::fprintf(stderr, "vibrobed: case %lld %.*s %3.0f%% (%zu/%zu done)\n", static_cast<long long>(case_id),
               static_cast<int>(stage.size()), stage.data(), 100 * fraction, done_ + failed_, total_);
}

}  // namespace vibrobed::campaign
