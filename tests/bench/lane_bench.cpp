// The lane paths side by side (include/vibrobed/core/lanes.hpp): each scene is
// prepared once, then every round times the same periods from the same state
// once per path, in turn, so a loaded machine slows all paths alike. Prints
// per path the median CPU time per sub-particle step (whole step, and the
// bonds + pairs phases alone) and the median of the round-by-round ratios to
// the two-lane path; checks that every path ends in the same state.
//   build/tests/bench/lane_bench [--rounds 7] [--periods 5]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/lanes.hpp"
#include "vibrobed/testing/scene_builders.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/state_hash.hpp"
#include "vibrobed/core/world.hpp"

namespace vibrobed {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Timing {
  double step_ns, kernel_ns;
  std::uint64_t hash;
};

Timing TimeOnce(const World& prepared, long steps) {
  World world = prepared;
  const StepProfile before = world.profile();
  const double t0 = bench::CpuSeconds();
  world.Steps(steps);
  const double cpu = bench::CpuSeconds() - t0;
  const StepProfile& after = world.profile();
  const int bonds = static_cast<int>(Phase::kBonds), pairs = static_cast<int>(Phase::kPairs);
  const double kernel = after.seconds[bonds] - before.seconds[bonds] + after.seconds[pairs] - before.seconds[pairs];
  const double subs = static_cast<double>(world.particles().size()) * static_cast<double>(steps);
  return {1e9 * cpu / subs, 1e9 * kernel / subs, StateHash(world)};
}

void Compare(const std::string& name, const SceneDef& scene, int warm_periods, int periods, int rounds) {
  World prepared(scene);
  PrepareInitialState(prepared, scene.run.seed);
  const long spp = std::lround(DrivePeriod(scene) / prepared.dt());
  prepared.Steps(warm_periods * spp);
  const std::vector<LanePath> paths = AvailableLanePaths();
  std::vector<std::vector<double>> step(paths.size()), kernel(paths.size()), step_ratio(paths.size()),
      kernel_ratio(paths.size());
  bool same = true;
  for (int r = 0; r < rounds; ++r) {
    std::vector<Timing> t;
    for (LanePath path : paths) {
      SetLanePath(path);
      t.push_back(TimeOnce(prepared, periods * spp));
    }
    for (std::size_t k = 0; k < paths.size(); ++k) {
      step[k].push_back(t[k].step_ns);
      kernel[k].push_back(t[k].kernel_ns);
      step_ratio[k].push_back(t[0].step_ns / t[k].step_ns);
      kernel_ratio[k].push_back(t[0].kernel_ns / t[k].kernel_ns);
      same = same && t[k].hash == t[0].hash;
    }
  }
  for (std::size_t k = 0; k < paths.size(); ++k) {
    std::printf("%-10s %-18s step %6.2f ns  bonds+pairs %6.2f ns  speed-up vs lanes2: step %.3f  bonds+pairs %.3f\n",
                name.c_str(), LanePathName(paths[k]).c_str(), Median(step[k]), Median(kernel[k]),
                Median(step_ratio[k]), Median(kernel_ratio[k]));
  }
  std::printf("%-10s same final state on every path: %s\n", name.c_str(), same ? "yes" : "NO");
  if (!same) std::exit(1);
}

}  // namespace
}  // namespace vibrobed

int main(int argc, char** argv) {
  using namespace vibrobed;
  int rounds = 7, periods = 5;
  for (int a = 1; a + 1 < argc; a += 2) {
    if (std::strcmp(argv[a], "--rounds") == 0) rounds = std::atoi(argv[a + 1]);
    if (std::strcmp(argv[a], "--periods") == 0) periods = std::atoi(argv[a + 1]);
  }
  std::printf("CPU time per sub-particle step, medians of %d rounds of %d periods (ns)\n", rounds, periods);
  Compare("paper", scenes::Maeno1995(5.0, 3.0, 30.0), 5, periods, rounds);
  for (int n : {1000, 4000, 16000}) Compare("discs" + std::to_string(n), scenes::Discs(n), 10, periods, rounds);
  return 0;
}
