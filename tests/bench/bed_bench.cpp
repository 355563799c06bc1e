// What each bed measurement (docs/MEASUREMENTS.md) costs on the settled paper
// case: one field sample (regions and cells), one tube-force pass, one flux
// pass, against one step of the World (BM_BedStep) for scale. A measurement
// that is not named costs nothing: the case runner does not build it.
//   build/tests/bench/bed_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/measure/bed_measurer.hpp"
#include "vibrobed/testing/scene_builders.hpp"
#include "vibrobed/core/world.hpp"

namespace vibrobed {
namespace {

SceneDef BenchScene() {
  SceneDef s = scenes::Maeno1995();
  s.measure.fields = s.measure.tube_force = s.measure.mouth_flux = true;
  return s;
}

World& Settled() {
  static std::unique_ptr<World> world;
  if (!world) {
    world = std::make_unique<World>(BenchScene());
    PrepareInitialState(*world, 1);
  }
  return *world;
}

void BM_BedStep(benchmark::State& state) {
  World world = Settled();
  for (auto _ : state) world.Step();
}

void BM_BedFieldSample(benchmark::State& state) {
  World& world = Settled();
  BedMeasurer m(world.scene(), world.plan().steps_per_period);
  for (auto _ : state) m.SampleFields(world, 0);
}

void BM_BedTubeForce(benchmark::State& state) {
  World& world = Settled();
  BedMeasurer m(world.scene(), world.plan().steps_per_period);
  for (auto _ : state) m.AddTubeForce(world, 0);
}

void BM_BedMouthFlux(benchmark::State& state) {
  World& world = Settled();
  BedMeasurer m(world.scene(), world.plan().steps_per_period);
  std::vector<double> x(static_cast<std::size_t>(world.grain_count())), z(x.size());
  for (int g = 0; g < world.grain_count(); ++g) {
    x[static_cast<std::size_t>(g)] = world.particles().x[static_cast<std::size_t>(g * world.per_grain())];
    z[static_cast<std::size_t>(g)] = world.particles().z[static_cast<std::size_t>(g * world.per_grain())];
  }
  for (auto _ : state) m.TrackFlux(x, z, 0);
}

BENCHMARK(BM_BedStep);
BENCHMARK(BM_BedFieldSample);
BENCHMARK(BM_BedTubeForce);
BENCHMARK(BM_BedMouthFlux);

}  // namespace
}  // namespace vibrobed

BENCHMARK_MAIN();
