// Step profile of one scene: where the time of World::Step goes, how often the
// neighbour lists are rebuilt, how many pairs are evaluated, and the cost per
// sub-particle step and per pair evaluation. Times whole vibration periods of a
// state settled once (settling is not timed), like core_bench.
//
//   build/tests/bench/step_profile --scene paper              # the paper's case, 40 periods, flow tracked
//   build/tests/bench/step_profile --scene discs --n 4000     # the LAMMPS comparison scene
//   build/tests/bench/step_profile --scene discs --n 1000 --skin 2.0 --json
//
// Options: --scene paper|discs, --n N (discs), --warm P (settling periods,
// default 5 for paper, 10 for discs), --periods P (timed, default 40 / 5),
// --skin S (overrides the scene's neighbour skin), --no-flow, --json.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <optional>
#include <string>

#include "bench_clock.hpp"
#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/measure/flow_tracker.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/state_hash.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

using bench::CpuSeconds;
using bench::MaxRssMiB;

struct Options {
  std::string scene = "paper";
  int n = 1000;
  long warm = -1;
  long periods = -1;
  double skin = -1.0;
  bool flow = true;
  bool json = false;
};

Options Parse(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> const char* {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (arg == "--scene") {
      o.scene = value();
    } else if (arg == "--n") {
      o.n = std::atoi(value());
    } else if (arg == "--warm") {
      o.warm = std::atol(value());
    } else if (arg == "--periods") {
      o.periods = std::atol(value());
    } else if (arg == "--skin") {
      o.skin = std::atof(value());
    } else if (arg == "--no-flow") {
      o.flow = false;
    } else if (arg == "--json") {
      o.json = true;
    } else {
      std::fprintf(stderr, "unknown option %s\n", arg.c_str());
      std::exit(2);
    }
  }
  return o;
}

int Main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  SceneDef scene;
  bool flow = o.flow;
  long warm = o.warm, periods = o.periods;
  if (o.scene == "paper") {
    scene = scenes::Maeno1995(5.0, 3.0, 30.0);
    if (warm < 0) warm = 5;
    if (periods < 0) periods = 40;
  } else if (o.scene == "discs") {
    scene = scenes::Discs(o.n);
    flow = false;
    if (warm < 0) warm = 10;
    if (periods < 0) periods = 5;
  } else {
    std::fprintf(stderr, "unknown scene %s (paper or discs)\n", o.scene.c_str());
    return 2;
  }
  if (o.skin >= 0.0) scene.neighbour.skin = o.skin;

  World world(scene);
  PrepareInitialState(world, scene.run.seed);
  const long spp = std::lround(DrivePeriod(scene) / world.dt());
  world.Steps(warm * spp);
  std::optional<FlowTracker> tracker;
  if (flow) {
    tracker.emplace(scene);
    tracker->Begin(world);
  }

  const StepProfile before = world.profile();
  const long builds0 = world.neighbours().builds(), second0 = world.neighbours().second_builds();
  double mobile_pairs = 0, wall_pairs = 0, contacts = 0, samples = 0;
  // Grain pairs actually in contact, sampled every 25 steps.
  auto count_contacts = [&world]() {
    const ParticleArrays& p = world.particles();
    const PairList& pairs = world.neighbours().mobile();
    long c = 0;
    for (std::size_t q = 0; q < pairs.size(); ++q) {
      const int i = pairs.i[q], j = pairs.j[q];
      const double dx = p.x[j] - p.x[i], dz = p.z[j] - p.z[i], r = p.radius[i] + p.radius[j];
      c += dx * dx + dz * dz < r * r;
    }
    return static_cast<double>(c);
  };
  const double bonds = static_cast<double>(world.bonds().size());
  const long steps = periods * spp;
  double cpu_excluded = 0.0, wall_excluded = 0.0;  // sampling the contacts is not part of the step
  const double cpu0 = CpuSeconds();
  const auto wall0 = std::chrono::steady_clock::now();
  for (long s = 0; s < steps && !world.failure(); ++s) {
    world.Step();
    if (tracker) {
      PhaseTimer timer(world.mutable_profile());
      tracker->Track(world);
      timer.Lap(Phase::kMeasure);
    }
    mobile_pairs += static_cast<double>(world.neighbours().mobile().size());
    if (s % 25 == 0) {
      const double c0 = CpuSeconds();
      const auto w0 = std::chrono::steady_clock::now();
      contacts += count_contacts();
      samples += 1;
      cpu_excluded += CpuSeconds() - c0;
      wall_excluded += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    }
    wall_pairs += static_cast<double>(world.neighbours().wall().size() + world.neighbours().second_wall().size());
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() - wall_excluded;
  const double cpu_s = CpuSeconds() - cpu0 - cpu_excluded;
  const double contacts_per_step = samples > 0 ? contacts / samples : 0.0;
  if (world.failure()) {
    std::fprintf(stderr, "world failed: %s\n", world.failure()->reason.c_str());
    return 1;
  }

  const double subs = static_cast<double>(world.particles().size());
  const double sub_steps = subs * static_cast<double>(steps);
  double phase[static_cast<int>(Phase::kCount)];
  double phase_total = 0.0;
  for (int k = 0; k < static_cast<int>(Phase::kCount); ++k) {
    phase[k] = world.profile().seconds[k] - before.seconds[k];
    phase_total += phase[k];
  }
  const double builds = static_cast<double>(world.neighbours().builds() - builds0);
  const double second = static_cast<double>(world.neighbours().second_builds() - second0);
  const double evals = bonds * static_cast<double>(steps) + mobile_pairs + wall_pairs;
  const double force_s = phase[static_cast<int>(Phase::kBonds)] + phase[static_cast<int>(Phase::kPairs)] +
                         phase[static_cast<int>(Phase::kWalls)];
  const double ns_sub_wall = 1e9 * wall_s / sub_steps;
  const double ns_sub_cpu = 1e9 * cpu_s / sub_steps;
  // Per pair evaluation: the whole step's wall time over every listed
  // interaction (springs, grain pairs, grain-wall pairs), and the force phases only.
  const double ns_eval_step = 1e9 * wall_s / evals;
  const double ns_eval_force = 1e9 * force_s / evals;
  const double ns_pair = mobile_pairs > 0 ? 1e9 * phase[static_cast<int>(Phase::kPairs)] / mobile_pairs : 0.0;
  const double ns_bond =
      bonds > 0 ? 1e9 * phase[static_cast<int>(Phase::kBonds)] / (bonds * static_cast<double>(steps)) : 0.0;
  const std::string hash = HashToHex(StateHash(world));

  if (o.json) {
    std::printf(
        "{\"scene\":\"%s\",\"sub_particles\":%.0f,\"steps\":%ld,\"skin\":%g,\"wall_s\":%.6f,\"cpu_s\":%.6f,"
        "\"sub_particle_steps_per_s_wall\":%.6e,\"sub_particle_steps_per_s_cpu\":%.6e,"
        "\"ns_per_sub_particle_step_wall\":%.3f,\"ns_per_sub_particle_step_cpu\":%.3f,"
        "\"ns_per_pair_evaluation_step\":%.3f,\"ns_per_pair_evaluation_force\":%.3f,"
        "\"ns_per_grain_pair\":%.3f,\"ns_per_spring\":%.3f,"
        "\"steps_per_full_rebuild\":%.3f,\"steps_per_lab_rebuild\":%.3f,"
        "\"mobile_pairs_per_step\":%.1f,\"grain_contacts_per_step\":%.1f,\"wall_pairs_per_step\":%.1f,\"springs_per_"
        "step\":%.0f,"
        "\"max_rss_MiB\":%.2f,\"state_hash\":\"%s\",\"phase_s\":{",
        o.scene.c_str(), subs, steps, scene.neighbour.skin, wall_s, cpu_s, sub_steps / wall_s, sub_steps / cpu_s,
        ns_sub_wall, ns_sub_cpu, ns_eval_step, ns_eval_force, ns_pair, ns_bond,
        builds > 0 ? static_cast<double>(steps) / builds : 0.0, second > 0 ? static_cast<double>(steps) / second : 0.0,
        mobile_pairs / static_cast<double>(steps), contacts_per_step, wall_pairs / static_cast<double>(steps), bonds,
        MaxRssMiB(), hash.c_str());
    for (int k = 0; k < static_cast<int>(Phase::kCount); ++k) {
      std::printf("%s\"%s\":%.6f", k ? "," : "", std::string(kPhaseNames[k]).c_str(), phase[k]);
    }
    std::printf("}}\n");
    return 0;
  }
  std::printf("scene %s: %.0f sub-particles, %ld steps timed (%ld periods after %ld settling), skin %g\n",
              o.scene.c_str(), subs, steps, periods, warm, scene.neighbour.skin);
  std::printf("  wall %.3f s, cpu %.3f s (cpu/wall %.2f)\n", wall_s, cpu_s, cpu_s / wall_s);
  std::printf("  %.2f ns per sub-particle step (wall; %.2f cpu), %.3g sub-particle steps/s (wall)\n", ns_sub_wall,
              ns_sub_cpu, sub_steps / wall_s);
  std::printf("  per step: %.0f springs, %.1f grain pairs listed (%.1f in contact), %.1f wall pairs listed\n", bonds,
              mobile_pairs / static_cast<double>(steps), contacts_per_step, wall_pairs / static_cast<double>(steps));
  std::printf(
      "  %.2f ns per pair evaluation (whole step), %.2f ns (force phases only); %.2f ns per grain pair, %.2f ns per "
      "spring\n",
      ns_eval_step, ns_eval_force, ns_pair, ns_bond);
  std::printf("  full rebuild every %.2f steps, lab-wall rebuild every %.2f steps\n",
              builds > 0 ? static_cast<double>(steps) / builds : 0.0,
              second > 0 ? static_cast<double>(steps) / second : 0.0);
  std::printf("  phases (share of the profiled %.3f s):\n", phase_total);
  for (int k = 0; k < static_cast<int>(Phase::kCount); ++k) {
    std::printf("    %-11s %8.3f s  %5.1f %%  %6.2f ns per sub-particle step\n", std::string(kPhaseNames[k]).c_str(),
                phase[k], 100.0 * phase[k] / phase_total, 1e9 * phase[k] / sub_steps);
  }
  std::printf("  peak RSS %.2f MiB, state hash %s\n", MaxRssMiB(), hash.c_str());
  return 0;
}

}  // namespace
}  // namespace vibrobed

int main(int argc, char** argv) { return vibrobed::Main(argc, argv); }
