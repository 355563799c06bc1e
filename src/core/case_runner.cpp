#include "vibrobed/core/case_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/measure/bed_measurer.hpp"
#include "vibrobed/core/measure/flow_tracker.hpp"
#include "vibrobed/core/measure/stationarity.hpp"
#include "vibrobed/core/measure/statistics.hpp"
#include "vibrobed/core/measure/surface_level.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/state_hash.hpp"
#include "vibrobed/core/world.hpp"

namespace vibrobed {
namespace {
using Clock = std::chrono::steady_clock;

// The energy budget may drift by this fraction of the energy turned over before the case fails.
constexpr double kEnergyBlowUp = 0.5;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

Snapshot TakeSnapshot(const World& world) {
  const ParticleArrays& p = world.particles();
  return Snapshot{world.time(), world.vessel_z(), p.x, p.z, p.vx, p.vz};
}

// Steps after t = 0 at which snapshots are taken.
std::vector<long> SnapshotSteps(const SceneDef& scene, long steps_per_period, long periods) {
  std::vector<long> steps;
  if (scene.measure.snapshot_every <= 0) return steps;
  std::vector<double> phases = scene.measure.snapshot_phases;
  if (phases.empty()) phases.push_back(0.0);
  for (long p = 0; p <= periods; p += scene.measure.snapshot_every) {
    for (double phase : phases) {
      const long s = p * steps_per_period + std::lround(phase * static_cast<double>(steps_per_period));
      if (s <= periods * steps_per_period) steps.push_back(s);
    }
  }
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  return steps;
}

class CaseRun {
 public:
  CaseRun(const SceneDef& scene, const CaseHooks& hooks) : scene_(scene), hooks_(hooks), world_(scene) {}

  CaseResult Run() {
    start_ = Clock::now();
    result_.seed = scene_.run.seed;
    result_.dt = world_.dt();
    try {
      const bool settled = PrepareInitialState(
          world_, scene_.run.seed, [this](double f) { Progress("settle", f); },
          [this] { return hooks_.stop_requested && hooks_.stop_requested(); });
      if (!settled) {
        result_.status = CaseStatus::kPending;
        result_.reason = "interrupted while settling";
        return Finish();
      }
    } catch (const InitialStateError& e) {
      return Fail(e.what(), 0);
    }
    result_.settle_steps = world_.step_count();
    if (world_.failure()) return Fail("during settling: " + world_.failure()->reason, world_.failure()->step);
    if (auto torn = TornBetweenChecks()) return Fail("during settling: " + *torn, world_.step_count());
    if (scene_.measure.delta_z) {
      const SurfaceLevels levels = MeasureSurfaceLevels(world_);
      result_.initial_delta_z = levels.delta_z;
      result_.initial_z_outside = levels.z_outside;
    }
    energy_start_ = world_.energy().Budget();
    activations_start_ = world_.monitors().containment_activations;
    RunPeriods();
    return Finish();
  }

 private:
  void Progress(std::string_view stage, double fraction) {
    if (hooks_.progress) hooks_.progress(stage, fraction);
  }

  CaseResult Fail(const std::string& reason, long step) {
    result_.status = CaseStatus::kFailed;
    result_.reason = reason;
    result_.fail_step = step;
    return Finish();
  }

  void RunPeriods() {
    const long spp = world_.plan().steps_per_period;
    const long periods = std::max(1L, std::lround(scene_.run.periods));
    const long transient = std::min<long>(scene_.run.transient_periods, periods - 1);
    const long strobe_offset = scene_.measure.strobe_phase > 0.0
                                   ? std::max(1L, std::lround(scene_.measure.strobe_phase * static_cast<double>(spp)))
                                   : spp;
    const std::vector<long> snapshot_steps = SnapshotSteps(scene_, spp, periods);
    std::size_t next_snapshot = 0;
    const long step0 = world_.step_count();
    auto maybe_snapshot = [&](long s) {
      while (next_snapshot < snapshot_steps.size() && snapshot_steps[next_snapshot] == s) {
        result_.snapshots.push_back(TakeSnapshot(world_));
        ++next_snapshot;
      }
    };
    maybe_snapshot(0);

    std::optional<FlowTracker> flow;
    if (scene_.measure.flow) flow.emplace(scene_);
    std::optional<BedMeasurer> bed;
    if (scene_.measure.fields || scene_.measure.tube_force || scene_.measure.mouth_flux) bed.emplace(scene_, spp);
    Clock::time_point window_start = Clock::now();
    long window_steps = 0;
    for (long p = 0; p < periods; ++p) {
      const bool in_window = p >= transient;
      if (p == transient) {
        window_start = Clock::now();
        if (flow) flow->Begin(world_);
        if (bed) bed->Begin(world_);
      }
      for (long s = 0; s < spp; ++s) {
        world_.Step();
        if (world_.failure()) {
          Fail(world_.failure()->reason, world_.failure()->step - step0);
          return;
        }
        if (in_window) {
          ++window_steps;
          if (flow) {
            PhaseTimer timer(world_.mutable_profile());
            flow->Track(world_);
            timer.Lap(Phase::kMeasure);
          }
          if (bed) {
            PhaseTimer timer(world_.mutable_profile());
            bed->AfterStep(world_, s);
            timer.Lap(Phase::kMeasure);
          }
        }
        if (s + 1 == strobe_offset) Strobe(p, in_window, flow);
        maybe_snapshot(world_.step_count() - step0);
      }
      result_.steps = world_.step_count() - step0;
      if (in_window && bed) bed->EndPeriod();
      if (in_window) result_.window_periods = static_cast<int>(p - transient + 1);
      if (auto torn = TornBetweenChecks()) {
        Fail(*torn + " in period " + std::to_string(p), result_.steps);
        return;
      }
      if (scene_.measure.energy) {
        const double residual = EnergyResidual();
        result_.monitors.energy_residual =
            std::max(std::isnan(result_.monitors.energy_residual) ? 0.0 : result_.monitors.energy_residual, residual);
        if (residual > kEnergyBlowUp) {
          Fail("energy grew beyond its budget (residual " + std::to_string(residual) + ")", result_.steps);
          return;
        }
      }
      if (scene_.run.wall_time_limit_s > 0 && Seconds(start_) > scene_.run.wall_time_limit_s) {
        Fail("wall-time limit of " + std::to_string(scene_.run.wall_time_limit_s) + " s exceeded", result_.steps);
        return;
      }
      if (hooks_.stop_requested && hooks_.stop_requested()) {
        result_.status = CaseStatus::kPending;
        result_.reason = "interrupted";
        return;
      }
      Progress("run", static_cast<double>(p + 1) / static_cast<double>(periods));
    }
    result_.timed_wall_s = Seconds(window_start);
    if (result_.timed_wall_s > 0) {
      result_.sub_particle_steps_per_s =
          static_cast<double>(world_.particles().size()) * static_cast<double>(window_steps) / result_.timed_wall_s;
    }
    result_.status = CaseStatus::kDone;
    if (flow) Collect(*flow);
    if (bed) result_.bed = bed->Finish();
  }

  void Strobe(long period, bool in_window, std::optional<FlowTracker>& flow) {
    PhaseTimer timer(world_.mutable_profile());
    result_.strobe_time.push_back(world_.time());
    if (scene_.measure.delta_z) {
      const SurfaceLevels levels = MeasureSurfaceLevels(world_);
      result_.z_inside.push_back(levels.z_inside);
      result_.z_outside.push_back(levels.z_outside);
      result_.delta_z.push_back(levels.delta_z);
    }
    if (in_window && flow) flow->Strobe(world_);
    if (scene_.measure.monitors) {
      CaseMonitors& m = result_.monitors;
      m.max_grains_outside = std::max(m.max_grains_outside, world_.CountGrainsOutside());
      const int tunnelling = world_.CountTunnelling();
      m.max_tunnelling = std::max(m.max_tunnelling, tunnelling);
      m.mean_tunnelling += (tunnelling - m.mean_tunnelling) / static_cast<double>(period + 1);
      m.max_below_bottom = std::max(m.max_below_bottom, world_.CountBelowBottom());
      const int folded = world_.CountFoldedGrains();
      m.max_folded_grains = std::max(m.max_folded_grains, folded);
      const double fraction = static_cast<double>(folded) / static_cast<double>(scene_.grains.count);
      const double strobes = static_cast<double>(period + 1);
      m.folded_fraction = period == 0 ? fraction : m.folded_fraction + (fraction - m.folded_fraction) / strobes;
    }
    timer.Lap(Phase::kMeasure);
  }

  // World::CheckHealth samples the state every few steps; the force loop
  // tracks the largest spring strain of every step (ForceMonitors). A strain
  // beyond torn_strain that recovered between two samples still tears the grain.
  std::optional<std::string> TornBetweenChecks() const {
    const double strain = world_.monitors().max_spring_strain;
    if (!(strain > scene_.run.torn_strain)) return std::nullopt;
    return "a grain was torn apart between health checks (max spring strain " + std::to_string(strain) + " > " +
           std::to_string(scene_.run.torn_strain) + ")";
  }

  double EnergyResidual() {
    const EnergyAccount& e = world_.energy();
    energy_scale_ = std::max(energy_scale_, e.kinetic + e.elastic);
    const double turnover = energy_scale_ + std::abs(e.wall_work) + e.dissipated;
    return turnover > 0 ? std::abs(e.Budget() - energy_start_) / turnover : 0.0;
  }

  void Collect(const FlowTracker& flow) {
    result_.I = flow.I();
    result_.I_per_period = result_.window_periods > 0 ? result_.I / result_.window_periods : result_.I;
    result_.I_period = flow.I_per_period();
    const StationarityReport i = AssessStationarity(result_.I_period, 0);
    result_.I_period_sem = i.window.sem;
    result_.I_period_inefficiency = i.window.inefficiency;
    result_.I_period_drift_z = i.drift_z;
    result_.I_period_halves_diff = i.halves_difference;
    result_.I_period_transient = i.detected_transient;
    result_.stationarity_flags |= i.flags << kIFlagShift;
    result_.gross_period = flow.gross_per_period();
    const NoiseFloor floor = flow.EstimateFloor();
    result_.I_noise_floor = floor.floor;
    result_.I_noise_sd = floor.sd;
    result_.I_noise_walk = floor.walk;
    result_.I_noise_plateau = floor.plateau_fraction;
    result_.flow_nx = flow.nx();
    result_.flow_nz = flow.nz();
    result_.flow_cell = flow.cell_size();
    flow.FlowField(result_.flow_jx, result_.flow_jz);
    result_.displacement_x = flow.displacement_x();
    result_.displacement_z = flow.displacement_z();
  }

  CaseResult Finish() {
    if (scene_.measure.delta_z && !result_.delta_z.empty()) {
      const long periods = static_cast<long>(result_.delta_z.size());
      const long transient = std::min<long>(scene_.run.transient_periods, periods);
      long first = transient;
      if ((periods - first) % 2 != 0) ++first;  // an even number of periods: the bed moves with 2T
      std::vector<double> outside(result_.z_outside.begin() + first, result_.z_outside.end());
      const StationarityReport dz = AssessStationarity(result_.delta_z, static_cast<int>(first));
      result_.delta_z_mean = dz.window.mean;
      result_.delta_z_sem = dz.window.sem;
      result_.delta_z_samples = dz.window.n;
      result_.delta_z_inefficiency = dz.window.inefficiency;
      result_.delta_z_drift_z = dz.drift_z;
      result_.delta_z_halves_diff = dz.halves_difference;
      // Strobe k (0-based) is taken at the end of period k + 1.
      result_.delta_z_transient = dz.detected_transient + 1;
      result_.stationarity_flags |= dz.flags;
      result_.z_outside_mean = CorrelatedStats(outside).mean;
    }
    const ForceMonitors& fm = world_.monitors();
    result_.monitors.max_overlap = fm.max_overlap;
    result_.monitors.max_spring_strain = fm.max_spring_strain;
    result_.monitors.containment_activations = fm.containment_activations;
    const long spp = world_.plan().steps_per_period;
    if (result_.steps > 0 && spp > 0) {
      result_.monitors.containment_per_period = static_cast<double>(fm.containment_activations - activations_start_) /
                                                (static_cast<double>(result_.steps) / static_cast<double>(spp));
    }
    result_.monitors.neighbour_builds = world_.neighbours().builds();
    result_.final_kinetic_energy = world_.KineticEnergy();
    result_.state_hash = StateHash(world_);
    result_.profile = world_.profile();
    result_.wall_s = Seconds(start_);
    return result_;
  }

  const SceneDef& scene_;
  const CaseHooks& hooks_;
  World world_;
  CaseResult result_;
  Clock::time_point start_;
  double energy_start_ = 0.0;
  double energy_scale_ = 0.0;
  long activations_start_ = 0;
};

}  // namespace

CaseResult RunCase(const SceneDef& scene, const CaseHooks& hooks) { return CaseRun(scene, hooks).Run(); }

double EstimatedCaseCost(const SceneDef& scene) {
  const StepPlan plan = StepPlan::For(scene);
  const double per_grain = plan.per_grain;
  const double run_steps = scene.run.periods * plan.period / plan.dt;
  return scene.grains.count * per_grain * (run_steps + static_cast<double>(plan.PreparationSteps()));
}

}  // namespace vibrobed
