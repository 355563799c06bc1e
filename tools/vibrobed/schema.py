"""The archive schema as the reader knows it: datasets, flags, status and
attempt outcome names, and which datasets each schema version added
(src/archive/schema.cpp, docs/ARCHIVE.md). vibrobed.archive re-exports all of it."""

from __future__ import annotations

from . import bed_schema as _bed_schema

FORMAT_NAME = "vibrobed-archive"
SCHEMA_VERSION = 4


# Bits of aggregates/flags (include/vibrobed/archive/archive.hpp AggregateFlag,
# docs/STATISTICS.md 2): name, one-letter code, what it means for the numbers.
AGGREGATE_FLAGS = (
    (1, "failures", "F", "more than 10% of the replicas failed: the mean is over the survivors, and a tear is likelier "
                         "in the most violent beds, so it may be biased; quote it only with that caveat"),
    (2, "drift", "D", "the replicas' window halves disagree (Student t, p < 0.01, delta z or I): the window is not "
                      "stationary; run longer or start the window later"),
    (4, "memory", "M", "the window's delta z depends on the initial delta z across replicas (slope p < 0.01): the "
                       "preparation still shows; use a pre-shake or a longer transient"),
    (8, "target_missed", "T", "adaptive replicas stopped (max_replicas or the failure limit) with the sem above its "
                              "target"),
    (16, "few_replicas", "R", "fewer than 3 done replicas: no honest error bar and no test (use 8 or more)"),
    (32, "modified", "X", "a replica ran with a physics override (rerun --set --allow-physics-change): it is not the "
                          "campaign's own case"),
)
# Bits of cases/stationarity_flags (docs/STATISTICS.md 1.4): delta z in bits
# 0-7, the per-period I in the same bits shifted by 8.
STATIONARITY_FLAGS = (
    (1, "drift", "the window's halves differ by more than 3 combined sems"),
    (2, "late_transient", "the transient detected from the data ends more than a quarter into the window"),
    (4, "few_samples", "a half of the window has fewer than 6 independent samples: the drift test cannot decide"),
)
I_FLAG_SHIFT = 8
# adaptive/decision values.
ADAPTIVE_DECISIONS = {-1: "not reached", 0: "start", 1: "more", 2: "target met", 3: "max_replicas", 4: "failure limit"}
SIGNIFICANCE = 0.01  # kAggregateSignificance


def aggregate_flag_names(bits: int) -> list[str]:
    return [name for bit, name, _, _ in AGGREGATE_FLAGS if int(bits) & bit]


def aggregate_flag_letters(bits: int) -> str:
    return "".join(letter if int(bits) & bit else "." for bit, _, letter, _ in AGGREGATE_FLAGS)


def stationarity_names(bits: int) -> list[str]:
    """'delta z: drift', 'I: few_samples', ... of one case's stationarity_flags."""
    out = []
    for label, shift in (("delta z", 0), ("I", I_FLAG_SHIFT)):
        out += [f"{label}: {name}" for bit, name, _ in STATIONARITY_FLAGS if (int(bits) >> shift) & bit]
    return out
# attempts/outcome; 4 is written by src/campaign/runner.cpp (kAttemptSuperseded).
ATTEMPT_OUTCOMES = {0: "interrupted", 1: "running (never finished)", 2: "done", 3: "failed",
                    4: "superseded by a rerun"}

# Root attributes (archive.cpp): integer ones and string ones.
INT_ATTRIBUTES = ("schema_version", "cases", "grid_points", "replicas", "max_periods", "max_window",
                  "flow_nx", "flow_nz", "snapshot_frames", "sub_particles")
STRING_ATTRIBUTES = ("format", "campaign_name", "axes", "campaign_seed")

# Pair classes of cases/max_overlap and phases of cases/profile_s, in column order.
PAIR_CLASSES = ("c-c", "c-r", "r-r", "c-v", "r-v", "plate")
PROFILE_PHASES = ("integrate", "neighbours", "bonds", "pairs", "walls", "fields", "checks", "measure")

# Every dataset of schema version 1: name -> (shape, units). Shapes use the
# names of the root attributes; "axes" is max(1, number of axis keys).
# Keep in step with src/archive/schema.cpp (tests/tools checks it).
SCHEMA = {
    "cases/case_id": ("cases", "1"),
    "cases/grid_index": ("cases", "1"),
    "cases/replica": ("cases", "1"),
    "cases/seed": ("cases", "1"),
    "cases/params": ("cases,axes", "scene units"),
    "cases/gamma": ("cases", "1"),
    "cases/omega": ("cases", "1/time"),
    "cases/dc": ("cases", "length"),
    "cases/status": ("cases", "enum"),
    "cases/reason": ("cases", "text"),
    "cases/modified": ("cases", "1"),
    "cases/worker_rank": ("cases", "1"),
    "cases/host": ("cases", "text"),
    "cases/start_time": ("cases", "s since epoch"),
    "cases/end_time": ("cases", "s since epoch"),
    "cases/wall_s": ("cases", "s"),
    "cases/timed_wall_s": ("cases", "s"),
    "cases/steps": ("cases", "1"),
    "cases/settle_steps": ("cases", "1"),
    "cases/fail_step": ("cases", "1"),
    "cases/dt": ("cases", "time"),
    "cases/sub_particle_steps_per_s": ("cases", "1/s"),
    "cases/state_hash": ("cases", "1"),
    "cases/final_kinetic_energy": ("cases", "energy"),
    "cases/initial_delta_z": ("cases", "length"),
    "cases/delta_z_mean": ("cases", "length"),
    "cases/delta_z_sem": ("cases", "length"),
    "cases/delta_z_inefficiency": ("cases", "strobes"),
    "cases/delta_z_drift_z": ("cases", "1"),
    "cases/delta_z_halves_diff": ("cases", "length"),
    "cases/delta_z_transient": ("cases", "periods"),
    "cases/delta_z_samples": ("cases", "1"),
    "cases/z_outside_mean": ("cases", "length"),
    "cases/strobe_time": ("cases,max_periods", "time"),
    "cases/z_inside": ("cases,max_periods", "length"),
    "cases/z_outside": ("cases,max_periods", "length"),
    "cases/delta_z": ("cases,max_periods", "length"),
    "cases/window_periods": ("cases", "1"),
    "cases/I": ("cases", "grains"),
    "cases/I_per_period": ("cases", "grains/period"),
    "cases/I_period": ("cases,max_window", "grains"),
    "cases/gross_period": ("cases,max_window", "crossings"),
    "cases/I_period_sem": ("cases", "grains"),
    "cases/I_period_inefficiency": ("cases", "periods"),
    "cases/I_period_drift_z": ("cases", "1"),
    "cases/I_period_halves_diff": ("cases", "grains"),
    "cases/I_period_transient": ("cases", "periods"),
    "cases/I_noise_floor": ("cases", "grains"),
    "cases/I_noise_sd": ("cases", "grains"),
    "cases/I_noise_walk": ("cases", "grains"),
    "cases/I_noise_plateau": ("cases", "1"),
    "cases/stationarity_flags": ("cases", "bits"),
    "cases/flow_jx": ("cases,flow_nz,flow_nx", "grains"),
    "cases/flow_jz": ("cases,flow_nz,flow_nx", "grains"),
    "cases/displacement_x": ("cases,flow_nz,flow_nx", "length"),
    "cases/displacement_z": ("cases,flow_nz,flow_nx", "length"),
    "cases/max_overlap": ("cases,6", "length"),
    "cases/max_spring_strain": ("cases", "1"),
    "cases/containment_activations": ("cases", "sub-particle steps"),
    "cases/max_grains_outside": ("cases", "grains"),
    "cases/max_tunnelling": ("cases", "ring discs"),
    "cases/mean_tunnelling": ("cases", "ring discs"),
    "cases/max_below_bottom": ("cases", "sub-particles"),
    "cases/max_folded_grains": ("cases", "grains"),
    "cases/folded_fraction": ("cases", "1"),
    "cases/containment_per_period": ("cases", "sub-particle steps/period"),
    "cases/energy_residual": ("cases", "1"),
    "cases/neighbour_builds": ("cases", "1"),
    "cases/profile_s": ("cases,8", "s"),
    "cases/snapshot_time": ("cases,snapshot_frames", "time"),
    "cases/snapshot_vessel_z": ("cases,snapshot_frames", "length"),
    "cases/snapshot_x": ("cases,snapshot_frames,sub_particles", "length"),
    "cases/snapshot_z": ("cases,snapshot_frames,sub_particles", "length"),
    "cases/snapshot_vx": ("cases,snapshot_frames,sub_particles", "length/time"),
    "cases/snapshot_vz": ("cases,snapshot_frames,sub_particles", "length/time"),
    "grid/params": ("grid_points,axes", "scene units"),
    "aggregates/delta_z_mean": ("grid_points", "length"),
    "aggregates/delta_z_sd": ("grid_points", "length"),
    "aggregates/delta_z_sem": ("grid_points", "length"),
    "aggregates/delta_z_n": ("grid_points", "1"),
    "aggregates/I_mean": ("grid_points", "grains"),
    "aggregates/I_sd": ("grid_points", "grains"),
    "aggregates/I_sem": ("grid_points", "grains"),
    "aggregates/I_n": ("grid_points", "1"),
    "aggregates/I_noise_floor_mean": ("grid_points", "grains"),
    "aggregates/I_excess_mean": ("grid_points", "grains"),
    "aggregates/I_excess_sem": ("grid_points", "grains"),
    "aggregates/folded_fraction_mean": ("grid_points", "1"),
    "aggregates/containment_per_period_mean": ("grid_points", "sub-particle steps/period"),
    "aggregates/done": ("grid_points", "1"),
    "aggregates/failed": ("grid_points", "1"),
    "aggregates/requested": ("grid_points", "1"),
    "aggregates/failure_fraction": ("grid_points", "1"),
    "aggregates/nonstationary": ("grid_points", "1"),
    "aggregates/delta_z_halves_p": ("grid_points", "1"),
    "aggregates/I_halves_p": ("grid_points", "1"),
    "aggregates/memory_slope": ("grid_points", "1"),
    "aggregates/memory_slope_se": ("grid_points", "1"),
    "aggregates/memory_p": ("grid_points", "1"),
    "aggregates/flags": ("grid_points", "bits"),
    "adaptive/requested": ("adaptive_rounds,grid_points", "1"),
    "adaptive/decision": ("adaptive_rounds,grid_points", "enum"),
    "adaptive/done": ("adaptive_rounds,grid_points", "1"),
    "adaptive/failed": ("adaptive_rounds,grid_points", "1"),
    "adaptive/delta_z_sem": ("adaptive_rounds,grid_points", "length"),
    "adaptive/I_sem": ("adaptive_rounds,grid_points", "grains"),
    "attempts/case_id": ("attempts", "1"),
    "attempts/run": ("attempts", "1"),
    "attempts/outcome": ("attempts", "enum"),
    "attempts/reason": ("attempts", "text"),
    "attempts/worker_rank": ("attempts", "1"),
    "attempts/host": ("attempts", "text"),
    "attempts/start_time": ("attempts", "s since epoch"),
    "attempts/end_time": ("attempts", "s since epoch"),
    "attempts/wall_s": ("attempts", "s"),
    "attempts/write_s": ("attempts", "s"),
    "runs/kind": ("runs", "text"),
    "runs/command": ("runs", "text"),
    "runs/start_time": ("runs", "s since epoch"),
    "runs/end_time": ("runs", "s since epoch"),
    "runs/ranks": ("runs", "1"),
    "runs/git_commit": ("runs", "text"),
    "runs/exit_code": ("runs", "1"),
    "runs/setup_s": ("runs", "s"),
    "runs/finalise_s": ("runs", "s"),
    "runs/scheduler_busy_s": ("runs", "s"),
    # Added with schema version 3.
    "cases/row_checksum": ("cases", "1"),
}
# Added to schema version 1 after its first archives were written (commit
# ae85584): absent from older version-1 archives, so optional here.
LATE_DATASETS = ("attempts/write_s", "runs/setup_s", "runs/finalise_s", "runs/scheduler_busy_s")
# New in schema version 2 (since = 2 in schema.cpp): read as missing values from version-1 archives.
SINCE_2 = tuple(k for k in SCHEMA if k.startswith(("adaptive/", "aggregates/requested", "aggregates/failure_fraction",
                                                   "aggregates/nonstationary", "aggregates/delta_z_halves_p",
                                                   "aggregates/I_halves_p", "aggregates/memory", "aggregates/flags",
                                                   "cases/modified", "cases/stationarity_flags")) or
                k.endswith(("_inefficiency", "_drift_z", "_halves_diff", "_transient", "I_period_sem")))
# New in schema version 3 (since = 3): the noise floor of I, the model-limit monitors and the row checksums.
SINCE_3 = ("cases/I_noise_floor", "cases/I_noise_sd", "cases/I_noise_walk", "cases/folded_fraction",
           "cases/containment_per_period", "aggregates/I_noise_floor_mean", "aggregates/I_excess_mean",
           "aggregates/I_excess_sem", "aggregates/folded_fraction_mean", "aggregates/containment_per_period_mean",
           "cases/row_checksum")
# New in schema version 4 (since = 4): the caged share of the noise floor (the floor itself
# changed meaning in 4: structure functions instead of block signs, docs/STATISTICS.md §6).
SINCE_4 = ("cases/I_noise_plateau",)
# New in schema version 3: the bed measurements (vibrobed.bed_schema), kept apart from SCHEMA because
# src/archive/bed_columns.cpp generates them; read as missing values from older archives.
BED_SCHEMA = _bed_schema.schema()
# Only in adaptive campaigns (attribute adaptive_rounds > 0).
ADAPTIVE_DATASETS = tuple(k for k in SCHEMA if k.startswith("adaptive/"))
SNAPSHOT_DATASETS = tuple(k for k in SCHEMA if k.startswith("cases/snapshot_"))
# New in schema version 3: a version-2 archive has no row checksums (0: none).
CHECKSUM_SINCE_3 = ("cases/row_checksum",)
PROVENANCE_TEXTS = ("provenance/campaign_text", "provenance/scene_text")

# Short labels of well-known axis keys, for titles and tables.
AXIS_LABELS = {"drive.gamma": "Γ", "drive.omega": "ω", "tube.dc": "Dc"}


def newer_than(name: str, version: int) -> bool:
    """True where dataset `name` is newer than an archive of schema `version` (read as missing)."""
    return ((name in SINCE_2 and version < 2) or (name in SINCE_3 and version < 3) or
            (name in SINCE_4 and version < 4))
