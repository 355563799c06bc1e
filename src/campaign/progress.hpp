// The campaign's progress on stderr: counts of finished cases, the ETA from
// the expected cost already done, and one line per stage of a case that rank 0
// runs itself (one rank). The master CPU clock measures the scheduler's own cost.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vibrobed/core/case_result.hpp"

namespace vibrobed::campaign {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t);

// CPU time of the calling thread: the master's own cost, whatever the machine's load.
double ThreadCpuSeconds();

// "42s", "3m07s", "1h02m03s"; "?" when not finite or negative.
std::string FormatDuration(double s);

// Counts of one invocation's cases, and the lines that report them.
class Progress {
 public:
  // `cost`: expected cost per case id; `todo`: the cases of this invocation.
  Progress(const std::vector<double>& cost, const std::vector<std::int64_t>& todo, double interval_s);

  void Count(std::int64_t case_id, CaseStatus s);
  void set_running(std::size_t running) { running_ = running; }
  std::size_t total() const { return total_; }

  void Report(bool final) const;
  // At most one line per interval.
  void ReportCase(std::int64_t case_id, std::string_view stage, double fraction);

 private:
  const std::vector<double>& cost_;
  double interval_s_;
  Clock::time_point start_;
  Clock::time_point last_case_report_ = Clock::now() - std::chrono::hours(1);
  std::size_t total_ = 0, done_ = 0, failed_ = 0, interrupted_ = 0, running_ = 0;
  double remaining_cost_ = 0, finished_cost_ = 0;
};

}  // namespace vibrobed::campaign
