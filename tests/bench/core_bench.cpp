// Core throughput benchmarks. Each benchmark starts from a state prepared once
// (settling is not timed) and times whole vibration periods.
//   build/tests/bench/core_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>

#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/measure/flow_tracker.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

// Settled worlds, prepared once per scene variant.
const World& Prepared(const std::string& key, const SceneDef& scene, long warm_periods = 0) {
  static std::map<std::string, std::unique_ptr<World>> cache;
  auto& slot = cache[key];
  if (!slot) {
    slot = std::make_unique<World>(scene);
    PrepareInitialState(*slot, scene.run.seed);
    const long spp = std::lround(DrivePeriod(scene) / slot->dt());
    slot->Steps(warm_periods * spp);
  }
  return *slot;
}

double MaxRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

void TimePeriods(benchmark::State& state, World world, long periods, bool flow) {
  const long spp = std::lround(DrivePeriod(world.scene()) / world.dt());
  std::optional<FlowTracker> tracker;
  if (flow) {
    tracker.emplace(world.scene());
    tracker->Begin(world);
  }
  long steps = 0;
  for (auto _ : state) {
    for (long s = 0; s < periods * spp; ++s) {
      world.Step();
      if (tracker) tracker->Track(world);
    }
    steps += periods * spp;
    if (world.failure()) state.SkipWithError(world.failure()->reason.c_str());
  }
  const double subs = static_cast<double>(world.particles().size());
  state.counters["sub_particle_steps_per_s"] =
      benchmark::Counter(subs * static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["ns_per_sub_particle_step"] =
      benchmark::Counter(subs * static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["max_rss_MiB"] = MaxRssMiB();
  state.counters["steps"] = static_cast<double>(periods * spp);
}

// The paper's case: 200 grains, Gamma 5, omega 3, Dc 30, 40 periods (~84,000 steps).
void BM_PaperCase40Periods(benchmark::State& state) {
  const SceneDef scene = scenes::Maeno1995(5.0, 3.0, 30.0);
  TimePeriods(state, Prepared("paper", scene, 5), 40, true);
}
BENCHMARK(BM_PaperCase40Periods)->Unit(benchmark::kSecond)->Iterations(1);

// What each effect and measurement costs: 5 periods of the paper's case with one thing changed.
enum Variant { kFull, kNoTube, kNoFlow, kMonitorsOff, kEnergyOn, kNoContainment, kGear };
void BM_PaperCaseEffect(benchmark::State& state) {
  const auto variant = static_cast<Variant>(state.range(0));
  SceneDef scene = scenes::Maeno1995(5.0, 3.0, 30.0);
  bool flow = true;
  switch (variant) {
    case kFull:
      break;
    case kNoTube:
      scene.tube.enabled = false;
      break;
    case kNoFlow:
      flow = false;
      break;
    case kMonitorsOff:
      scene.measure.monitors = false;
      break;
    case kEnergyOn:
      scene.measure.energy = true;
      break;
    case kNoContainment:
      scene.containment.enabled = false;
      break;
    case kGear:
      scene.run.integrator = Integrator::kGear;
      break;
  }
  static const char* kLabels[] = {"full", "no_tube", "no_flow", "monitors_off", "energy_on", "no_containment", "gear"};
  state.SetLabel(kLabels[variant]);
  TimePeriods(state, Prepared(std::string("effect") + kLabels[variant], scene, 5), 5, flow);
}
BENCHMARK(BM_PaperCaseEffect)->DenseRange(kFull, kGear)->Unit(benchmark::kMillisecond)->Iterations(3);

// The disc scene compared with LAMMPS (tests/bench/peer_bench.py, tests/bench/LAMMPS.md): N
// discs, settled 10 periods, timed 5 periods. Second argument: the neighbour
// skin in tenths (10 = the scene's default 1.0; LAMMPS runs with neighbor 3.0).
void BM_Discs(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  SceneDef scene = scenes::Discs(n);
  scene.neighbour.skin = 0.1 * static_cast<double>(state.range(1));
  TimePeriods(state, Prepared("discs" + std::to_string(n) + "/" + std::to_string(state.range(1)), scene, 10), 5, false);
}
BENCHMARK(BM_Discs)
    ->ArgsProduct({{1000, 4000, 16000}, {10, 30}})
    ->ArgNames({"n", "skin10"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// The paper's case with its step profile: ns per sub-particle step and per
// pair evaluation, and the share of each phase (World::profile()).
void BM_PaperCaseProfile(benchmark::State& state) {
  SceneDef scene = scenes::Maeno1995(5.0, 3.0, 30.0);
  scene.neighbour.skin = 0.1 * static_cast<double>(state.range(0));
  World world = Prepared("paper-profile" + std::to_string(state.range(0)), scene, 5);
  const long spp = std::lround(DrivePeriod(scene) / world.dt());
  const StepProfile before = world.profile();
  double evaluations = 0.0;
  long steps = 0;
  for (auto _ : state) {
    for (long s = 0; s < 10 * spp; ++s) {
      world.Step();
      evaluations += static_cast<double>(world.bonds().size() + world.neighbours().mobile().size() +
                                         world.neighbours().wall().size() + world.neighbours().second_wall().size());
    }
    steps += 10 * spp;
  }
  const double subs = static_cast<double>(world.particles().size()) * static_cast<double>(steps);
  double total = 0.0;
  for (int k = 0; k < static_cast<int>(Phase::kCount); ++k) total += world.profile().seconds[k] - before.seconds[k];
  for (int k = 0; k < static_cast<int>(Phase::kCount); ++k) {
    state.counters[std::string("share_") + std::string(kPhaseNames[k])] =
        (world.profile().seconds[k] - before.seconds[k]) / total;
  }
  state.counters["ns_per_sub_particle_step"] =
      benchmark::Counter(subs, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["ns_per_pair_evaluation"] =
      benchmark::Counter(evaluations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["max_rss_MiB"] = MaxRssMiB();
}
BENCHMARK(BM_PaperCaseProfile)->Arg(10)->Arg(20)->ArgName("skin10")->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace vibrobed

BENCHMARK_MAIN();
