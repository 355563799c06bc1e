#include "schema.hpp"

#include <stdexcept>

#include "bed_columns.hpp"
#include "column_bindings.hpp"
#include "vibrobed/core/case_result.hpp"

namespace vibrobed::archive {
namespace {
// The bed measurements' columns follow the table below (bed_columns.cpp binds them).
std::vector<Column> WithBedColumns(std::vector<Column> columns) {
  const std::vector<Column>& bed = BedColumns();
  columns.insert(columns.end(), bed.begin(), bed.end());
  return columns;
}

// A dataset the writers would leave unwritten, or a binding to nothing, is a
// programming error: refuse the table at once, naming it.
std::vector<Column> Checked(std::vector<Column> columns) {
  const std::vector<std::string> problems = BindingProblems(columns, ResultColumns(), AggregateColumns());
  if (!problems.empty()) {
    std::string text = "archive schema table and column bindings disagree:";
    for (const std::string& p : problems) text += "\n  " + p;
    throw std::logic_error(text);
  }
  return columns;
}
}  // namespace

const std::vector<Column>& Columns() {
  using T = ColumnType;
  using S = ColumnShape;
  static const std::vector<Column> columns = Checked(WithBedColumns({
      // Plan: known at creation.
      {"cases/case_id", T::kI64, S::kCases, "1", "case id: its row; stable once written"},
      {"cases/grid_index", T::kI64, S::kCases, "1", "row of /grid/params this case belongs to"},
      {"cases/replica", T::kI32, S::kCases, "1", "seed replica index within the grid point"},
      {"cases/seed", T::kU64, S::kCases, "1", "initial-state seed, from (campaign seed, canonical parameter values, replica) only"},
      {"cases/params", T::kF64, S::kCaseAxes, "scene units",
       "swept axis values (index into the axis list for non-numbers); axis keys in attribute 'axes'"},
      {"cases/gamma", T::kF64, S::kCases, "1", "drive Gamma = a omega^2 / g of the case's scene"},
      {"cases/omega", T::kF64, S::kCases, "1/time", "drive angular frequency of the case's scene"},
      {"cases/dc", T::kF64, S::kCases, "length", "tube centre-line width Dc (NaN without tube)"},
      // Status: written by the worker.
      {"cases/status", T::kI32, S::kCases, "enum",
       "the case's status; attribute 'enum' lists each code with its name (reserved: an adaptive replica not "
       "requested)", 1, &StatusEnumText},
      {"cases/reason", T::kReason, S::kCases, "text", "why the case failed or was interrupted"},
      {"cases/modified", T::kI32, S::kCases, "1",
       "1: the last attempt ran with a physics override (rerun --set --allow-physics-change, recorded in "
       "runs/command); 0: the campaign's own scene", 2},
      {"cases/worker_rank", T::kI32, S::kCases, "1", "MPI rank of the last attempt"},
      {"cases/host", T::kHost, S::kCases, "text", "host of the last attempt"},
      {"cases/start_time", T::kF64, S::kCases, "s since epoch", "start of the last attempt"},
      {"cases/end_time", T::kF64, S::kCases, "s since epoch", "end of the last attempt"},
      {"cases/wall_s", T::kF64, S::kCases, "s", "wall time of the last attempt"},
      {"cases/timed_wall_s", T::kF64, S::kCases, "s", "wall time of the measurement window"},
      {"cases/steps", T::kI64, S::kCases, "1", "time steps after t = 0"},
      {"cases/settle_steps", T::kI64, S::kCases, "1", "time steps of the initial-state protocol"},
      {"cases/fail_step", T::kI64, S::kCases, "1", "step after t = 0 at which the case failed, -1 if it did not"},
      {"cases/dt", T::kF64, S::kCases, "time", "time step used"},
      {"cases/sub_particle_steps_per_s", T::kF64, S::kCases, "1/s", "throughput over the measurement window"},
      {"cases/state_hash", T::kU64, S::kCases, "1", "FNV-1a hash of the final positions, velocities and time"},
      {"cases/final_kinetic_energy", T::kF64, S::kCases, "energy", "kinetic energy at the end"},
      // Surface levels.
      {"cases/initial_delta_z", T::kF64, S::kCases, "length", "delta z after settling, at t = 0"},
      {"cases/delta_z_mean", T::kF64, S::kCases, "length",
       "mean delta z over the measurement window (even number of strobes)"},
      {"cases/delta_z_sem", T::kF64, S::kCases, "length",
       "correlation-aware standard error of delta_z_mean: sd / sqrt(N / g) (docs/STATISTICS.md 1.1)"},
      {"cases/delta_z_inefficiency", T::kF64, S::kCases, "strobes",
       "statistical inefficiency g of the window's delta z: strobes per independent sample", 2},
      {"cases/delta_z_drift_z", T::kF64, S::kCases, "1",
       "drift test: (second half - first half) / combined sem of the window's delta z", 2},
      {"cases/delta_z_halves_diff", T::kF64, S::kCases, "length",
       "mean delta z of the window's second half minus its first half", 2},
      {"cases/delta_z_transient", T::kI32, S::kCases, "periods",
       "end of the transient of delta z detected from the data (Chodera 2016), from t = 0", 2},
      {"cases/delta_z_samples", T::kI32, S::kCases, "1", "strobes in delta_z_mean"},
      {"cases/z_outside_mean", T::kF64, S::kCases, "length", "mean outside surface level over the window"},
      {"cases/strobe_time", T::kF64, S::kCasePeriods, "time", "time of each strobe (end of each period)"},
      {"cases/z_inside", T::kF64, S::kCasePeriods, "length", "surface level inside the tube at each strobe, lab frame"},
      {"cases/z_outside", T::kF64, S::kCasePeriods, "length",
       "surface level outside the tube at each strobe, lab frame"},
      {"cases/delta_z", T::kF64, S::kCasePeriods, "length", "z_inside - z_outside at each strobe"},
      // Flow.
      {"cases/window_periods", T::kI32, S::kCases, "1", "periods in the measurement window"},
      {"cases/I", T::kF64, S::kCases, "grains",
       "convection strength: sum over faces of |net crossings| over the window"},
      {"cases/I_per_period", T::kF64, S::kCases, "grains/period", "I divided by the window periods"},
      {"cases/I_period", T::kF64, S::kCaseWindow, "grains",
       "sum over faces of |net crossings| within each window period"},
      {"cases/gross_period", T::kF64, S::kCaseWindow, "crossings", "all face crossings within each window period"},
      {"cases/I_period_sem", T::kF64, S::kCases, "grains", "correlation-aware sem of the mean of I_period", 2},
      {"cases/I_period_inefficiency", T::kF64, S::kCases, "periods", "statistical inefficiency g of I_period", 2},
      {"cases/I_period_drift_z", T::kF64, S::kCases, "1", "drift test of I_period over the window's halves", 2},
      {"cases/I_period_halves_diff", T::kF64, S::kCases, "grains",
       "mean I_period of the window's second half minus its first half", 2},
      {"cases/I_period_transient", T::kI32, S::kCases, "periods",
       "detected end of the transient of I_period, from the window's start", 2},
      {"cases/I_noise_floor", T::kF64, S::kCases, "grains",
       "expected I without persistent flow: the faces' structure functions extrapolated to the window "
       "(docs/STATISTICS.md 6); schema 3 archives hold the older block-sign estimate, too high where grains are caged", 3},
      {"cases/I_noise_sd", T::kF64, S::kCases, "grains", "standard deviation of I around I_noise_floor without flow", 3},
      {"cases/I_noise_walk", T::kF64, S::kCases, "grains",
       "upper bound of the floor: every gross crossing an independent +-1 step, E|net| summed over faces", 3},
      {"cases/I_noise_plateau", T::kF64, S::kCases, "1",
       "caged share of the floor's window variance: the plateau a / (a + b P) of the structure function", 4},
      {"cases/stationarity_flags", T::kI32, S::kCases, "bits",
       "delta z bits 0-7, I_period bits 8-15: 1 drift, 2 late transient, 4 few samples; 0: stationary", 2},
      {"cases/flow_jx", T::kF64, S::kCaseFlow, "grains",
       "flow field per cell: (F_left + F_right) / 2 of net face crossings"},
      {"cases/flow_jz", T::kF64, S::kCaseFlow, "grains",
       "flow field per cell: (F_bottom + F_top) / 2 of net face crossings"},
      {"cases/displacement_x", T::kF64, S::kCaseFlow, "length",
       "summed strobe-to-strobe x displacements of grains starting in the cell"},
      {"cases/displacement_z", T::kF64, S::kCaseFlow, "length",
       "summed strobe-to-strobe z displacements of grains starting in the cell"},
      // Monitors.
      {"cases/max_overlap", T::kF64, S::kCaseOverlap, "length",
       "max overlap per pair class: c-c, c-r, r-r, c-v, r-v, plate"},
      {"cases/max_spring_strain", T::kF64, S::kCases, "1", "max |d - l| / l of internal springs (> 0.5: torn)"},
      {"cases/containment_activations", T::kI64, S::kCases, "sub-particle steps",
       "steps x sub-particles with a side backstop pushing"},
      {"cases/max_grains_outside", T::kI32, S::kCases, "grains", "max over strobes of grains outside the vessel"},
      {"cases/max_tunnelling", T::kI32, S::kCases, "ring discs",
       "max over strobes of ring discs inside a foreign centre disc"},
      {"cases/mean_tunnelling", T::kF64, S::kCases, "ring discs",
       "mean over strobes of ring discs inside a foreign centre disc"},
      {"cases/max_below_bottom", T::kI32, S::kCases, "sub-particles",
       "max over strobes of sub-particles below the bottom line"},
      {"cases/max_folded_grains", T::kI32, S::kCases, "grains",
       "max over strobes of folded grains (a ring diagonal < Rc + Rr)"},
      {"cases/folded_fraction", T::kF64, S::kCases, "1", "mean over strobes of folded grains / grains", 3},
      {"cases/containment_per_period", T::kF64, S::kCases, "sub-particle steps/period",
       "containment activations after t = 0 per vibration period", 3},
      {"cases/energy_residual", T::kF64, S::kCases, "1",
       "max relative drift of the energy budget (NaN unless measured)"},
      {"cases/neighbour_builds", T::kI64, S::kCases, "1", "Verlet list rebuilds"},
      {"cases/profile_s", T::kF64, S::kCasePhases, "s",
       "time per step phase: integrate, neighbours, bonds, pairs, walls, fields, checks, measure"},
      {"cases/row_checksum", T::kU64, S::kCases, "1",
       "FNV-1a 64 of the row's bytes in every other per-case dataset, with its index (docs/ARCHIVE.md); 0: none", 3},
      // Snapshots (only when the scene asks).
      {"cases/snapshot_time", T::kF64, S::kCaseFrames, "time", "time of each snapshot"},
      {"cases/snapshot_vessel_z", T::kF64, S::kCaseFrames, "length", "vessel displacement at each snapshot"},
      {"cases/snapshot_x", T::kF64, S::kCaseFrameParticles, "length", "sub-particle x, lab frame"},
      {"cases/snapshot_z", T::kF64, S::kCaseFrameParticles, "length", "sub-particle z, lab frame"},
      {"cases/snapshot_vx", T::kF64, S::kCaseFrameParticles, "length/time", "sub-particle x velocity"},
      {"cases/snapshot_vz", T::kF64, S::kCaseFrameParticles, "length/time", "sub-particle z velocity"},
      // Grid and aggregates.
      {"grid/params", T::kF64, S::kGridAxes, "scene units", "axis values of each grid point; keys in attribute 'axes'"},
      {"aggregates/delta_z_mean", T::kF64, S::kGrid, "length", "mean over finished replicas of delta_z_mean"},
      {"aggregates/delta_z_sd", T::kF64, S::kGrid, "length", "standard deviation over replicas of delta_z_mean"},
      {"aggregates/delta_z_sem", T::kF64, S::kGrid, "length", "standard error: sd / sqrt(n)"},
      {"aggregates/delta_z_n", T::kI32, S::kGrid, "1", "replicas with a finite delta_z_mean"},
      {"aggregates/I_mean", T::kF64, S::kGrid, "grains", "mean over finished replicas of I"},
      {"aggregates/I_sd", T::kF64, S::kGrid, "grains", "standard deviation over replicas of I"},
      {"aggregates/I_sem", T::kF64, S::kGrid, "grains", "standard error of I_mean"},
      {"aggregates/I_n", T::kI32, S::kGrid, "1", "replicas with a finite I"},
      {"aggregates/I_noise_floor_mean", T::kF64, S::kGrid, "grains", "mean over finished replicas of I_noise_floor", 3},
      {"aggregates/I_excess_mean", T::kF64, S::kGrid, "grains",
       "mean over finished replicas of I - I_noise_floor (the convection above noise)", 3},
      {"aggregates/I_excess_sem", T::kF64, S::kGrid, "grains", "standard error of I_excess_mean over replicas", 3},
      {"aggregates/folded_fraction_mean", T::kF64, S::kGrid, "1", "mean over finished replicas of folded_fraction", 3},
      {"aggregates/containment_per_period_mean", T::kF64, S::kGrid, "sub-particle steps/period",
       "mean over finished replicas of containment_per_period", 3},
      {"aggregates/done", T::kI32, S::kGrid, "1", "replicas done"},
      {"aggregates/failed", T::kI32, S::kGrid, "1", "replicas failed"},
      {"aggregates/requested", T::kI32, S::kGrid, "1", "replicas requested (adaptive: so far; else all)", 2},
      {"aggregates/failure_fraction", T::kF64, S::kGrid, "1", "failed / (done + failed); flag above 0.1", 2},
      {"aggregates/nonstationary", T::kI32, S::kGrid, "1", "done replicas with a stationarity flag", 2},
      {"aggregates/delta_z_halves_p", T::kF64, S::kGrid, "1",
       "Student t p value of the replicas' window-halves difference of delta z (flag below 0.01)", 2},
      {"aggregates/I_halves_p", T::kF64, S::kGrid, "1",
       "Student t p value of the replicas' window-halves difference of I_period (flag below 0.01)", 2},
      {"aggregates/memory_slope", T::kF64, S::kGrid, "1",
       "least-squares slope of delta_z_mean against initial_delta_z over the replicas", 2},
      {"aggregates/memory_slope_se", T::kF64, S::kGrid, "1", "standard error of memory_slope", 2},
      {"aggregates/memory_p", T::kF64, S::kGrid, "1", "two-sided p value of memory_slope = 0 (flag below 0.01)", 2},
      {"aggregates/flags", T::kI32, S::kGrid, "bits",
       "1 failures, 2 drift, 4 memory, 8 target missed, 16 few replicas, 32 modified cases; 0: trusted (docs/STATISTICS.md 2)", 2},
      // Adaptive decisions, one row per round (only in adaptive campaigns).
      {"adaptive/requested", T::kI32, S::kAdaptive, "1", "replicas requested after the round's decision", 2},
      {"adaptive/decision", T::kI32, S::kAdaptive, "enum",
       "-1 not reached, 0 start, 1 more replicas, 2 target met, 3 max_replicas reached, 4 failure limit", 2},
      {"adaptive/done", T::kI32, S::kAdaptive, "1", "replicas done when the decision was taken", 2},
      {"adaptive/failed", T::kI32, S::kAdaptive, "1", "replicas failed when the decision was taken", 2},
      {"adaptive/delta_z_sem", T::kF64, S::kAdaptive, "length", "sem of delta z over replicas at the decision", 2},
      {"adaptive/I_sem", T::kF64, S::kAdaptive, "grains", "sem of I over replicas at the decision", 2},
      // Every attempt, every invocation.
      {"attempts/case_id", T::kI64, S::kAttempts, "1", "case of the attempt, -1: unused row"},
      {"attempts/run", T::kI32, S::kAttempts, "1", "row of /runs that made the attempt"},
      {"attempts/outcome", T::kI32, S::kAttempts, "enum",
       "0 interrupted, 1 running (never finished), 2 done, 3 failed, 4 superseded by a rerun"},
      {"attempts/reason", T::kReason, S::kAttempts, "text", "failure or interruption reason"},
      {"attempts/worker_rank", T::kI32, S::kAttempts, "1", "MPI rank"},
      {"attempts/host", T::kHost, S::kAttempts, "text", "host"},
      {"attempts/start_time", T::kF64, S::kAttempts, "s since epoch", "start"},
      {"attempts/end_time", T::kF64, S::kAttempts, "s since epoch", "end"},
      {"attempts/wall_s", T::kF64, S::kAttempts, "s", "wall time"},
      {"attempts/write_s", T::kF64, S::kAttempts, "s", "time spent writing this attempt's rows to the archive"},
      {"runs/kind", T::kKind, S::kRuns, "text", "sweep, resume, rerun or run"},
      {"runs/command", T::kCommand, S::kRuns, "text", "command line"},
      {"runs/start_time", T::kF64, S::kRuns, "s since epoch", "start of the invocation"},
      {"runs/end_time", T::kF64, S::kRuns, "s since epoch", "end of the invocation (NaN if it never ended)"},
      {"runs/ranks", T::kI32, S::kRuns, "1", "MPI ranks"},
      {"runs/git_commit", T::kHost, S::kRuns, "text", "git commit of the binary"},
      {"runs/exit_code", T::kI32, S::kRuns, "1", "exit code, -1 while running or if killed"},
      {"runs/setup_s", T::kF64, S::kRuns, "s", "parsing, planning and creating or opening the archive"},
      {"runs/finalise_s", T::kF64, S::kRuns, "s", "final flush, aggregates and close"},
      {"runs/scheduler_busy_s", T::kF64, S::kRuns, "s", "master time spent dispatching and receiving (without sleeps)"},
  }));
  return columns;
}

const Column& FindColumn(std::string_view name) {
  for (const Column& c : Columns()) {
    if (name == c.name) return c;
  }
  throw std::logic_error("no dataset " + std::string(name) + " in the archive schema table");
}

}  // namespace vibrobed::archive
