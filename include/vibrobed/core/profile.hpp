// Wall-clock time per phase of World::Step (LAMMPS-style timer breakdown).
#pragma once

#include <array>
#include <chrono>
#include <string_view>

namespace vibrobed {

enum class Phase : int {
  kIntegrate = 0,  // both Verlet half-steps, or Gear predict and correct
  kNeighbours,     // displacement check and list rebuilds
  kBonds,          // internal springs
  kPairs,          // grain-grain contacts
  kWalls,          // grain-wall contacts, plate, containment, flat walls
  kFields,         // gravity and drag
  kChecks,         // blow-up detection
  kMeasure,        // measurements (timed by the case runner)
  kCount,
};

constexpr std::array<std::string_view, static_cast<int>(Phase::kCount)> kPhaseNames = {
    "integrate", "neighbours", "bonds", "pairs", "walls", "fields", "checks", "measure"};

struct StepProfile {
  std::array<double, static_cast<int>(Phase::kCount)> seconds{};
  long steps = 0;
  double Total() const {
    double t = 0;
    for (double s : seconds) t += s;
    return t;
  }
};

// Adds the time since construction (or the last Lap) to one phase.
class PhaseTimer {
 public:
  explicit PhaseTimer(StepProfile& profile) : profile_(profile), last_(Clock::now()) {}
  void Lap(Phase phase) {
    const auto now = Clock::now();
    profile_.seconds[static_cast<int>(phase)] += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }

 private:
  using Clock = std::chrono::steady_clock;
  StepProfile& profile_;
  Clock::time_point last_;
};

}  // namespace vibrobed
