#include "progress.hpp"

#include <time.h>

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
  char text[32];
  const long total = std::lround(s);
  std::snprintf(text, sizeof text, "%ldh%02ldm%02lds", total / 3600, (total / 60) % 60, total % 60);
  return total >= 3600 ? text : text + 3;
}

Progress::Progress(const std::vector<double>& cost, const std::vector<std::int64_t>& todo, double interval_s)
    : cost_(cost), interval_s_(interval_s), start_(Clock::now()), total_(todo.size()) {
  for (std::int64_t c : todo) remaining_cost_ += cost_[static_cast<std::size_t>(c)];
}

void Progress::Count(std::int64_t case_id, CaseStatus s) {
  if (s == CaseStatus::kDone) ++done_;
  if (s == CaseStatus::kFailed) ++failed_;
  if (s == CaseStatus::kPending) ++interrupted_;
  finished_cost_ += cost_[static_cast<std::size_t>(case_id)];
}

void Progress::Report(bool final) const {
  const double elapsed = Since(start_);
  const double eta = finished_cost_ > 0 ? elapsed * (remaining_cost_ - finished_cost_) / finished_cost_ : NAN;
  const std::size_t finished = done_ + failed_ + interrupted_;
  std::fprintf(stderr, "vibrobed: %s%zu/%zu done, %zu failed, %zu running, %zu pending%s, elapsed %s, ETA %s\n",
               final ? "finished: " : "", done_, total_, failed_, running_, total_ - finished - running_ + interrupted_,
               interrupted_ ? (" (" + std::to_string(interrupted_) + " interrupted)").c_str() : "",
               FormatDuration(elapsed).c_str(), final ? "0s" : FormatDuration(eta).c_str());
}

void Progress::ReportCase(std::int64_t case_id, std::string_view stage, double fraction) {
  if (Since(last_case_report_) < interval_s_) return;
  last_case_report_ = Clock::now();
  std::fprintf(stderr, "vibrobed: case %lld %.*s %3.0f%% (%zu/%zu done)\n", static_cast<long long>(case_id),
               static_cast<int>(stage.size()), stage.data(), 100 * fraction, done_ + failed_, total_);
}

}  // namespace vibrobed::campaign
