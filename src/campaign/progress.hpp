// The campaign's progress on stderr: counts of finished cases, the ETA from
// the expected cost already done, and one line per stage of a case that rank 0
// runs itself (one rank). The master CPU clock measures the scheduler's own cost.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vibrobed/core/case_result.hpp"

namespace vibrobed::campaign {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t);

// CPU time of the calling thread: the master's own cost, whatever the machine's load.
double ThreadCpuSeconds();

// "42s", "3m07s", "1h02m03s"; "?" when not finite or negative.
std::string FormatDuration(double s);

// What the ETA is estimated from: the expected cost (campaign_plan.hpp, in
// sub-particle steps) of the cases not started and of those running, and the
// measured wall time per unit cost of the cases done so far.
struct EtaInput {
  double pending_cost = 0;                         // cases not started
  std::vector<std::pair<double, double>> running;  // (cost, seconds running so far)
  double done_cost = 0, done_wall_s = 0;           // completed cases: expected cost, wall time
  int workers = 1;
};

// Seconds until the remaining cases are done: their cost times the measured
// seconds per unit cost, spread over the workers, and never less than the
// longest running case still needs. NaN before any case completed.
double EstimateEta(const EtaInput& in);

// Counts of one invocation's cases, and the lines that report them.
class Progress {
 public:
  // `cost`: expected cost per case id; `todo`: the cases of this invocation;
  // `workers`: ranks running cases at once.
  Progress(const std::vector<double>& cost, const std::vector<std::int64_t>& todo, double interval_s, int workers = 1);

  // A case was handed to a worker (its wall time starts).
  void Start(std::int64_t case_id);
  void Count(std::int64_t case_id, CaseStatus s);
  double Eta() const;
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
  int workers_ = 1;
  double pending_cost_ = 0;                            // not started
  double done_cost_ = 0, done_wall_s_ = 0;             // completed (done, or failed when none is done)
  double failed_cost_ = 0, failed_wall_s_ = 0;
  std::vector<std::pair<std::int64_t, Clock::time_point>> started_;  // running: case, start
};

}  // namespace vibrobed::campaign
