// Work-precision measurements of the serial core: what accuracy costs in time
// (docs/ACCURACY.md; python3 -m vibrobed.studies.accuracy drives it and plots the result).
//
//   build/tests/bench/accuracy contacts   [--dts LIST]
//   build/tests/bench/accuracy trajectory [--dts LIST] [--periods P] [--warm P] [--ref-factor F]
//   build/tests/bench/accuracy skin       [--skins LIST] [--periods P] [--warm P] [--check-steps N] [--repeat R]
//
// Every mode prints one CSV table (header first) on stdout, progress on stderr.
// LIST is comma separated. Costs are CPU seconds of this process
// (CLOCK_PROCESS_CPUTIME_ID; the machine is shared, CPU time is the steadier
// measure) and wall seconds.
//
// contacts:   worst and mean error over 32 contact starts spread across one
//             step, of the restitution coefficient and the contact time of a
//             disc against an immovable vessel disc, two free discs and a disc
//             on the plate, against the analytic values of docs/MODEL.md §2.
// trajectory: the paper case (Gamma 5, omega 3, Dc 30, seed 1) settled once at
//             dt = 1e-3 (Verlet), optionally vibrated --warm periods, then run
//             --periods periods from that same state with each integrator and
//             dt (steps per period a multiple of 8); RMS, median and max
//             position difference at horizons T/8 ... --periods against a
//             reference at min(dt) / F (both integrators; Gear's is the
//             reference, the Verlet-Gear gap of the two reference runs is the
//             floor). Costs are the fastest of --repeat runs. A further run with
//             the energy budget and monitors gives the budget residual (as
//             CaseResult monitors.energy_residual) and the max spring strain.
// skin:       the same state run --periods periods at dt 1e-3 (Verlet) for each
//             neighbour skin: cost (fastest of --repeat), list builds, and the
//             position difference after --check-steps steps against skin 1 and
//             against brute force, with a round-off control (skin 1, one
//             coordinate moved by 1e-13).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"
#include "vibrobed/testing/single_contact.hpp"

namespace vibrobed {
namespace {

using bench::CpuSeconds;
using bench::WallSeconds;

struct Cost {
  double cpu0 = CpuSeconds(), wall0 = WallSeconds();
  double cpu() const { return CpuSeconds() - cpu0; }
  double wall() const { return WallSeconds() - wall0; }
};

std::vector<double> ParseList(const char* text) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) values.push_back(std::strtod(item.c_str(), nullptr));
  }
  return values;
}

const char* IntegratorName(Integrator integrator) { return integrator == Integrator::kVerlet ? "verlet" : "gear"; }

struct Options {
  std::string mode;
  std::vector<double> dts{0.016, 0.008, 0.004, 0.002, 0.001, 5e-4, 2.5e-4, 1.25e-4};
  std::vector<double> skins{0.0, 0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0};
  double periods = -1.0;
  double warm = 0.0;
  int ref_factor = 8;
  long check_steps = 500;
  int repeat = 2;
};

Options Parse(int argc, char** argv) {
  Options o;
  if (argc < 2) {
    std::fprintf(stderr, "usage: accuracy contacts|trajectory|skin [options] (see the file header)\n");
    std::exit(2);
  }
  o.mode = argv[1];
  for (int a = 2; a < argc; ++a) {
    const std::string arg = argv[a];
    if (a + 1 >= argc) {
      std::fprintf(stderr, "accuracy: %s needs a value\n", arg.c_str());
      std::exit(2);
    }
    const char* v = argv[++a];
    if (arg == "--dts") {
      o.dts = ParseList(v);
    } else if (arg == "--skins") {
      o.skins = ParseList(v);
    } else if (arg == "--periods") {
      o.periods = std::strtod(v, nullptr);
    } else if (arg == "--warm") {
      o.warm = std::strtod(v, nullptr);
    } else if (arg == "--ref-factor") {
      o.ref_factor = std::atoi(v);
    } else if (arg == "--check-steps") {
      o.check_steps = std::atol(v);
    } else if (arg == "--repeat") {
      o.repeat = std::atoi(v);
    } else {
      std::fprintf(stderr, "accuracy: unknown option %s\n", arg.c_str());
      std::exit(2);
    }
  }
  return o;
}

// ---- Single contacts (docs/MODEL.md §2, as tests/core/contact_test.cpp) ----

using experiments::Bounce;
using experiments::Collide;
using Target = experiments::ContactTarget;

int Contacts(const Options& o) {
  std::printf(
      "target,integrator,dt_target,dt,e_ref,e_err_max,e_err_mean,time_ref,time_relerr_max,time_relerr_mean,"
      "phases,cpu_s,wall_s,steps_per_contact\n");
  constexpr int kPhases = 32;
  for (Target target : {Target::kWallDisc, Target::kFreeDisc, Target::kPlate}) {
    const experiments::ContactExpectation ref = experiments::AnalyticContact(target);
    for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
      for (double dt_target : o.dts) {
        const Cost cost;
        double e_max = 0, e_sum = 0, t_max = 0, t_sum = 0, dt = 0;
        long steps = 0;
        int good = 0;
        for (int k = 0; k < kPhases; ++k) {
          const Bounce b = Collide(target, integrator, dt_target, 5.0 + (k + 0.5) / kPhases);
          dt = b.dt;
          steps += b.steps;
          if (!std::isfinite(b.e) || !std::isfinite(b.time)) continue;
          ++good;
          const double de = std::abs(b.e - ref.e), dtime = std::abs(b.time - ref.time) / ref.time;
          e_max = std::max(e_max, de);
          t_max = std::max(t_max, dtime);
          e_sum += de;
          t_sum += dtime;
        }
        if (good < kPhases) e_max = t_max = std::nan("");  // a contact never completed: unstable
        std::printf("%s,%s,%.6g,%.9g,%.9g,%.6e,%.6e,%.9g,%.6e,%.6e,%d,%.6e,%.6e,%.1f\n",
                    experiments::ContactTargetName(target), IntegratorName(integrator), dt_target, dt, ref.e, e_max,
                    e_sum / std::max(good, 1), ref.time, t_max, t_sum / std::max(good, 1), good, cost.cpu(),
                    cost.wall(), static_cast<double>(steps) / kPhases);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}

// ---- The paper case from one settled state ----

struct State {
  std::vector<double> x, z, vx, vz;
  double time = 0.0;
};

SceneDef PaperScene() {
  SceneDef s = scenes::Maeno1995(5.0, 3.0, 30.0);
  s.measure = MeasureDef{};
  return s;
}

// Settled once at dt = 1e-3 (Verlet), then `warm` vibration periods.
State SettledState(double warm) {
  SceneDef s = PaperScene();
  World world(s);
  std::fprintf(stderr, "accuracy: settling the paper case (dt %.4g)...\n", world.dt());
  PrepareInitialState(world, s.run.seed);
  if (warm > 0) world.Steps(std::lround(warm * DrivePeriod(s) / world.dt()));
  if (world.failure()) {
    std::fprintf(stderr, "accuracy: settling failed: %s\n", world.failure()->reason.c_str());
    std::exit(1);
  }
  const ParticleArrays& p = world.particles();
  return State{p.x, p.z, p.vx, p.vz, world.time()};
}

void Load(World& world, const State& state) {
  world.SetBodyActive(kExtensionBody, false);
  world.SetVesselMotion(CaseDrive(world));
  world.SetTime(state.time);
  ParticleArrays& p = world.mutable_particles();
  p.x = state.x;
  p.z = state.z;
  p.vx = state.vx;
  p.vz = state.vz;
  world.Refresh();
}

struct RunOutcome {
  std::vector<State> at;  // states at the checkpoints (horizons)
  double cpu_s = 0.0, wall_s = 0.0;
  long steps = 0, builds = 0;
  double energy_residual = std::nan("");
  double max_strain = std::nan("");
  std::string failure;
};

// Steps of T / steps_per_period for `periods` periods; the state is kept at
// each horizon (in periods, a multiple of 1 / 8: steps_per_period is a multiple of 8).
RunOutcome RunFrom(const State& state, SceneDef s, long steps_per_period, double periods,
                   const std::vector<double>& horizons, bool measure) {
  s.run.dt = DrivePeriod(s) / static_cast<double>(steps_per_period);
  s.measure.energy = measure;
  s.measure.monitors = measure;
  World world(s);
  Load(world, state);
  RunOutcome r;
  const double b0 = world.energy().Budget();
  double scale = 0.0, residual = 0.0;
  const long total = std::lround(periods * static_cast<double>(steps_per_period));
  std::vector<long> marks;  // checkpoints and period ends, in steps
  for (double h : horizons) marks.push_back(std::lround(h * static_cast<double>(steps_per_period)));
  for (long p = 1; p * steps_per_period <= total; ++p) marks.push_back(p * steps_per_period);
  std::sort(marks.begin(), marks.end());
  marks.erase(std::unique(marks.begin(), marks.end()), marks.end());
  const Cost cost;
  long done = 0;
  for (long mark : marks) {
    if (mark > total) break;
    world.Steps(mark - done);
    done = mark;
    if (measure && done % steps_per_period == 0) {  // as CaseResult monitors.energy_residual: at period ends
      const EnergyAccount& e = world.energy();
      scale = std::max(scale, e.kinetic + e.elastic);
      const double turnover = scale + std::abs(e.wall_work) + e.dissipated;
      residual = std::max(residual, std::abs(e.Budget() - b0) / turnover);
    }
    for (double h : horizons) {
      if (std::lround(h * static_cast<double>(steps_per_period)) == done) {
        const ParticleArrays& p = world.particles();
        r.at.push_back(State{p.x, p.z, p.vx, p.vz, world.time()});
      }
    }
  }
  r.cpu_s = cost.cpu();
  r.wall_s = cost.wall();
  r.steps = world.step_count();
  r.builds = world.neighbours().builds();
  if (world.failure()) r.failure = world.failure()->reason;
  for (char& c : r.failure) {
    if (c == ',') c = ';';
  }
  if (measure) {
    r.energy_residual = residual;
    r.max_strain = world.monitors().max_spring_strain;
  }
  return r;
}

struct Difference {
  double rms = 0.0, max = 0.0, median = 0.0;
};

// Per sub-particle position differences: root mean square, largest, median.
Difference Compare(const State& a, const State& b) {
  Difference d;
  double sum = 0.0;
  std::vector<double> each(a.x.size());
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    const double d2 = (a.x[i] - b.x[i]) * (a.x[i] - b.x[i]) + (a.z[i] - b.z[i]) * (a.z[i] - b.z[i]);
    sum += d2;
    each[i] = std::sqrt(d2);
    d.max = std::max(d.max, each[i]);
  }
  d.rms = std::sqrt(sum / static_cast<double>(a.x.size()));
  std::nth_element(each.begin(), each.begin() + static_cast<long>(each.size() / 2), each.end());
  d.median = each.empty() ? 0.0 : each[each.size() / 2];
  if (!std::isfinite(sum)) d.rms = d.max = d.median = std::nan("");
  return d;
}

int Trajectory(const Options& o) {
  const double periods = o.periods > 0 ? o.periods : 2.0;
  std::vector<double> horizons;
  for (double h : {0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0}) {
    if (h <= periods) horizons.push_back(h);
  }
  const SceneDef base = PaperScene();
  const double period = DrivePeriod(base);
  const State start = SettledState(o.warm);
  std::vector<long> ns;  // steps per period, multiples of 8 so the horizons fall on steps
  long n_max = 0;
  for (double dt : o.dts) {
    ns.push_back(8 * std::max(1L, std::lround(period / dt / 8.0)));
    n_max = std::max(n_max, ns.back());
  }
  const long n_ref = n_max * o.ref_factor;
  const double dt_ref = period / static_cast<double>(n_ref);
  auto dt_of = [&](long n) { return period / static_cast<double>(n); };
  std::fprintf(stderr, "accuracy: references at dt %.4g (%ld steps per period)...\n", dt_ref, n_ref);
  SceneDef gear = base;
  gear.run.integrator = Integrator::kGear;
  const RunOutcome ref = RunFrom(start, gear, n_ref, periods, horizons, false);
  const RunOutcome ref_v = RunFrom(start, base, n_ref, periods, horizons, false);
  std::printf(
      "integrator,dt_target,dt,steps_per_period,horizon_periods,warm_periods,rms_dx,median_dx,max_dx,ref_dt,"
      "ref_gap_rms,ref_gap_max,cpu_s_per_period,wall_s_per_period,builds,energy_residual,max_strain,"
      "energy_cpu_s_per_period,failure\n");
  std::vector<Difference> floor;
  for (std::size_t h = 0; h < horizons.size(); ++h) {
    floor.push_back(Compare(ref.at[h], ref_v.at[h]));
    std::fprintf(stderr, "accuracy: reference gap Verlet-Gear at %g periods: rms %.3e max %.3e\n", horizons[h],
                 floor[h].rms, floor[h].max);
    for (int which = 0; which < 2; ++which) {
      const RunOutcome& r = which == 0 ? ref : ref_v;
      const Difference d = which == 0 ? Difference{} : floor[h];
      std::printf("%s,%.6g,%.9g,%ld,%g,%g,%.6e,%.6e,%.6e,%.9g,%.6e,%.6e,%.6e,%.6e,%ld,,,,%s\n",
                  which == 0 ? "gear_ref" : "verlet_ref", dt_ref, dt_ref, n_ref, horizons[h], o.warm, d.rms, d.median,
                  d.max, dt_ref, floor[h].rms, floor[h].max, r.cpu_s / periods, r.wall_s / periods, r.builds,
                  r.failure.c_str());
    }
  }
  std::fflush(stdout);
  for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
    SceneDef s = base;
    s.run.integrator = integrator;
    for (std::size_t k = 0; k < ns.size(); ++k) {
      std::fprintf(stderr, "accuracy: %s dt %.4g\n", IntegratorName(integrator), dt_of(ns[k]));
      RunOutcome run = RunFrom(start, s, ns[k], periods, horizons, false);
      for (int rep = 1; rep < o.repeat; ++rep) {  // the fastest of the repeats: the machine is shared
        const RunOutcome again = RunFrom(start, s, ns[k], periods, horizons, false);
        run.cpu_s = std::min(run.cpu_s, again.cpu_s);
        run.wall_s = std::min(run.wall_s, again.wall_s);
      }
      const RunOutcome energy = RunFrom(start, s, ns[k], periods, horizons, true);
      const std::string failure = run.failure.empty() ? energy.failure : run.failure;
      for (std::size_t h = 0; h < horizons.size(); ++h) {
        const Difference d = h < run.at.size() && run.failure.empty()
                                 ? Compare(run.at[h], ref.at[h])
                                 : Difference{std::nan(""), std::nan(""), std::nan("")};
        std::printf("%s,%.6g,%.9g,%ld,%g,%g,%.6e,%.6e,%.6e,%.9g,%.6e,%.6e,%.6e,%.6e,%ld,%.6e,%.6f,%.6e,%s\n",
                    IntegratorName(integrator), o.dts[k], dt_of(ns[k]), ns[k], horizons[h], o.warm, d.rms, d.median,
                    d.max, dt_ref, floor[h].rms, floor[h].max, run.cpu_s / periods, run.wall_s / periods, run.builds,
                    energy.energy_residual, energy.max_strain, energy.cpu_s / periods, failure.c_str());
      }
      std::fflush(stdout);
    }
  }
  return 0;
}

// ---- Neighbour skin ----

int Skin(const Options& o) {
  const double periods = o.periods > 0 ? o.periods : 5.0;
  const State start = SettledState(o.warm);
  const SceneDef base = PaperScene();
  const long spp = std::lround(DrivePeriod(base) / ActualDt(base));
  // Short runs for the trajectory comparison: skin 1 (the default) and brute force.
  auto short_run = [&](SceneDef s) {
    World world(s);
    Load(world, start);
    world.Steps(o.check_steps);
    const ParticleArrays& p = world.particles();
    return State{p.x, p.z, p.vx, p.vz, world.time()};
  };
  SceneDef brute = base;
  brute.neighbour.method = NeighbourMethod::kBruteForce;
  const State ref_brute = short_run(brute);
  SceneDef unit = base;
  unit.neighbour.skin = 1.0;
  const State ref_unit = short_run(unit);
  // Round-off control: skin 1 again, one coordinate moved by 1e-13 (a few
  // ulps): how far chaos carries a round-off-sized difference in check_steps.
  double control = 0.0;
  {
    World world(unit);
    State moved = start;
    moved.x[0] += 1e-13;
    Load(world, moved);
    world.Steps(o.check_steps);
    const ParticleArrays& p = world.particles();
    control = Compare(State{p.x, p.z, p.vx, p.vz, world.time()}, ref_unit).max;
    std::fprintf(stderr, "accuracy: round-off control (x[0] + 1e-13): max |dx| %.3e after %ld steps\n", control,
                 o.check_steps);
  }
  std::printf(
      "skin,periods,steps,cpu_s,wall_s,cpu_s_per_period,builds,wall_builds,second_builds,steps_per_build,"
      "check_steps,max_dx_vs_skin1,max_dx_vs_brute,identical_to_skin1,roundoff_control_max_dx,failure\n");
  for (double skin : o.skins) {
    SceneDef s = base;
    s.neighbour.skin = skin;
    const State check = short_run(s);
    const Difference vs_unit = Compare(check, ref_unit);
    const Difference vs_brute = Compare(check, ref_brute);
    bool identical = true;
    for (std::size_t i = 0; i < check.x.size(); ++i) {
      identical = identical && check.x[i] == ref_unit.x[i] && check.z[i] == ref_unit.z[i];
    }
    double best_cpu = 1e300, best_wall = 1e300;
    long builds = 0, wall_builds = 0, second_builds = 0, steps = 0;
    std::string failure;
    for (int rep = 0; rep < std::max(1, o.repeat); ++rep) {
      World world(s);
      Load(world, start);
      const Cost cost;
      world.Steps(std::lround(periods * static_cast<double>(spp)));
      best_cpu = std::min(best_cpu, cost.cpu());
      best_wall = std::min(best_wall, cost.wall());
      builds = world.neighbours().builds();
      wall_builds = world.neighbours().wall_builds();
      second_builds = world.neighbours().second_builds();
      steps = world.step_count();
      if (world.failure()) failure = world.failure()->reason;
    }
    for (char& c : failure) {
      if (c == ',') c = ';';
    }
    std::fprintf(stderr, "accuracy: skin %.3g: %.2f s cpu, %ld builds\n", skin, best_cpu, builds);
    std::printf("%.6g,%g,%ld,%.6e,%.6e,%.6e,%ld,%ld,%ld,%.3f,%ld,%.6e,%.6e,%d,%.6e,%s\n", skin, periods, steps,
                best_cpu, best_wall, best_cpu / periods, builds, wall_builds, second_builds,
                builds > 0 ? static_cast<double>(steps) / static_cast<double>(builds) : 0.0, o.check_steps, vs_unit.max,
                vs_brute.max, identical ? 1 : 0, control, failure.c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace
}  // namespace vibrobed

int main(int argc, char** argv) {
  const vibrobed::Options o = vibrobed::Parse(argc, argv);
  if (o.mode == "contacts") return vibrobed::Contacts(o);
  if (o.mode == "trajectory") return vibrobed::Trajectory(o);
  if (o.mode == "skin") return vibrobed::Skin(o);
  std::fprintf(stderr, "accuracy: unknown mode %s (contacts, trajectory, skin)\n", o.mode.c_str());
  return 2;
}
