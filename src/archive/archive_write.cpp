// Independent raw writes of one case's, attempt's or run's rows (any rank),
// rank 0's aggregates, and the collective growth of /attempts and /runs.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "aggregate_columns.hpp"
#include "bed_columns.hpp"
#include "archive_handles.hpp"
#include "column_storage.hpp"
#include "h5_util.hpp"
#include "schema.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {

void Archive::WriteRunning(std::int64_t case_id, int rank, const std::string& host, double start_time) {
  const std::int32_t status = static_cast<std::int32_t>(CaseStatus::kRunning);
  const std::int32_t r = rank;
  const std::string h = FixedString(host, kHostLength);
  WriteRowSlab(h5_->Dataset("cases/worker_rank"), H5T_NATIVE_INT32, h5_->dxpl.get(), case_id, &r, 1, "worker_rank");
  H5Handle host_type = StringType(kHostLength);
  WriteRowSlab(h5_->Dataset("cases/host"), host_type.get(), h5_->dxpl.get(), case_id, h.data(), 1, "host");
  WriteRowSlab(h5_->Dataset("cases/start_time"), H5T_NATIVE_DOUBLE, h5_->dxpl.get(), case_id, &start_time, 1,
               "start_time");
  ClearRowChecksum(case_id);  // before the status: a running row never carries a checksum
  WriteRowSlab(h5_->Dataset("cases/status"), H5T_NATIVE_INT32, h5_->dxpl.get(), case_id, &status, 1, "status");
}

void Archive::WriteResult(std::int64_t case_id, const CaseResult& r, int rank, const std::string& host,
                          double start_time, double end_time) {
  const hid_t dxpl = h5_->dxpl.get();
  auto f64 = [&](const char* name, double v) {
    WriteRowSlab(h5_->Dataset(name), H5T_NATIVE_DOUBLE, dxpl, case_id, &v, 1, name);
  };
  auto i64 = [&](const char* name, std::int64_t v) {
    WriteRowSlab(h5_->Dataset(name), H5T_NATIVE_INT64, dxpl, case_id, &v, 1, name);
  };
  auto i32 = [&](const char* name, std::int32_t v) {
    WriteRowSlab(h5_->Dataset(name), H5T_NATIVE_INT32, dxpl, case_id, &v, 1, name);
  };
  auto u64 = [&](const char* name, std::uint64_t v) {
    WriteRowSlab(h5_->Dataset(name), H5T_NATIVE_UINT64, dxpl, case_id, &v, 1, name);
  };
  auto row = [&](const char* name, const std::vector<double>& v) {
    if (!v.empty()) WriteRowSlab(h5_->Dataset(name), H5T_NATIVE_DOUBLE, dxpl, case_id, v.data(), v.size(), name);
  };
  i32("cases/worker_rank", rank);
  {
    const std::string h = FixedString(host, kHostLength);
    H5Handle type = StringType(kHostLength);
    WriteRowSlab(h5_->Dataset("cases/host"), type.get(), dxpl, case_id, h.data(), 1, "host");
  }
  f64("cases/start_time", start_time);
  f64("cases/end_time", end_time);
  f64("cases/wall_s", r.wall_s);
  f64("cases/timed_wall_s", r.timed_wall_s);
  i64("cases/steps", r.steps);
  i64("cases/settle_steps", r.settle_steps);
  i64("cases/fail_step", r.fail_step);
  f64("cases/dt", r.dt);
  f64("cases/sub_particle_steps_per_s", r.sub_particle_steps_per_s);
  u64("cases/state_hash", r.state_hash);
  f64("cases/final_kinetic_energy", r.final_kinetic_energy);
  f64("cases/initial_delta_z", r.initial_delta_z);
  f64("cases/delta_z_mean", r.delta_z_mean);
  f64("cases/delta_z_sem", r.delta_z_sem);
  i32("cases/delta_z_samples", r.delta_z_samples);
  f64("cases/delta_z_inefficiency", r.delta_z_inefficiency);
  f64("cases/delta_z_drift_z", r.delta_z_drift_z);
  f64("cases/delta_z_halves_diff", r.delta_z_halves_diff);
  i32("cases/delta_z_transient", r.delta_z_transient);
  f64("cases/z_outside_mean", r.z_outside_mean);
  row("cases/strobe_time", r.strobe_time);
  row("cases/z_inside", r.z_inside);
  row("cases/z_outside", r.z_outside);
  row("cases/delta_z", r.delta_z);
  i32("cases/window_periods", r.window_periods);
  f64("cases/I", r.I);
  f64("cases/I_per_period", r.I_per_period);
  row("cases/I_period", r.I_period);
  row("cases/gross_period", r.gross_period);
  f64("cases/I_period_sem", r.I_period_sem);
  f64("cases/I_period_inefficiency", r.I_period_inefficiency);
  f64("cases/I_period_drift_z", r.I_period_drift_z);
  f64("cases/I_period_halves_diff", r.I_period_halves_diff);
  i32("cases/I_period_transient", r.I_period_transient);
  f64("cases/I_noise_floor", r.I_noise_floor);
  f64("cases/I_noise_sd", r.I_noise_sd);
  f64("cases/I_noise_walk", r.I_noise_walk);
  i32("cases/stationarity_flags", static_cast<std::int32_t>(r.stationarity_flags));
  if (r.flow_nx == layout_.flow_nx && r.flow_nz == layout_.flow_nz) {
    row("cases/flow_jx", r.flow_jx);
    row("cases/flow_jz", r.flow_jz);
    row("cases/displacement_x", r.displacement_x);
    row("cases/displacement_z", r.displacement_z);
  }
  if (layout_.schema_version >= kBedColumnsSince) {
    ForEachBedValue(r, f64, row);
  }
  const std::vector<double> overlap(r.monitors.max_overlap.begin(), r.monitors.max_overlap.end());
  row("cases/max_overlap", overlap);
  f64("cases/max_spring_strain", r.monitors.max_spring_strain);
  i64("cases/containment_activations", r.monitors.containment_activations);
  i32("cases/max_grains_outside", r.monitors.max_grains_outside);
  i32("cases/max_tunnelling", r.monitors.max_tunnelling);
  f64("cases/mean_tunnelling", r.monitors.mean_tunnelling);
  i32("cases/max_below_bottom", r.monitors.max_below_bottom);
  i32("cases/max_folded_grains", r.monitors.max_folded_grains);
  f64("cases/folded_fraction", r.monitors.folded_fraction);
  f64("cases/containment_per_period", r.monitors.containment_per_period);
  f64("cases/energy_residual", r.monitors.energy_residual);
  i64("cases/neighbour_builds", r.monitors.neighbour_builds);
  const std::vector<double> profile(r.profile.seconds.begin(), r.profile.seconds.end());
  row("cases/profile_s", profile);
  if (layout_.snapshot_frames > 0 && !r.snapshots.empty()) {
    const std::size_t frames =
        std::min<std::size_t>(r.snapshots.size(), static_cast<std::size_t>(layout_.snapshot_frames));
    std::vector<double> times, vz;
    for (std::size_t k = 0; k < frames; ++k) {
      times.push_back(r.snapshots[k].time);
      vz.push_back(r.snapshots[k].vessel_z);
    }
    row("cases/snapshot_time", times);
    row("cases/snapshot_vessel_z", vz);
    const std::size_t n = static_cast<std::size_t>(layout_.sub_particles);
    for (const auto& [name, member] :
         {std::pair{"cases/snapshot_x", &Snapshot::x}, std::pair{"cases/snapshot_z", &Snapshot::z},
          std::pair{"cases/snapshot_vx", &Snapshot::vx}, std::pair{"cases/snapshot_vz", &Snapshot::vz}}) {
      std::vector<double> block(static_cast<std::size_t>(layout_.snapshot_frames) * n, kNaN);
      for (std::size_t k = 0; k < frames; ++k) {
        const std::vector<double>& v = r.snapshots[k].*member;
        std::copy_n(v.begin(), std::min(n, v.size()), block.begin() + static_cast<std::ptrdiff_t>(k * n));
      }
      row(name, block);
    }
  }
  // The row checksum is written by WriteStatus, just before the status commits the row.
}

void Archive::WriteStatus(std::int64_t case_id, CaseStatus status, const std::string& reason) {
  // A committed (done or failed) row gets the checksum of its contents with this
  // status and reason, written just before them; any other row has none.
  if (status == CaseStatus::kDone || status == CaseStatus::kFailed) {
    WriteRowChecksum(case_id, RowCommit{status, reason});
  } else {
    ClearRowChecksum(case_id);
  }
  const std::string text = FixedString(reason, kReasonLength);
  H5Handle type = StringType(kReasonLength);
  WriteRowSlab(h5_->Dataset("cases/reason"), type.get(), h5_->dxpl.get(), case_id, text.data(), 1, "reason");
  const std::int32_t s = static_cast<std::int32_t>(status);
  WriteRowSlab(h5_->Dataset("cases/status"), H5T_NATIVE_INT32, h5_->dxpl.get(), case_id, &s, 1, "status");
}

void Archive::WriteModified(std::int64_t case_id, bool modified) {
  const std::int32_t m = modified ? 1 : 0;
  WriteRowSlab(h5_->Dataset("cases/modified"), H5T_NATIVE_INT32, h5_->dxpl.get(), case_id, &m, 1, "modified");
}

void Archive::WriteAttempt(std::int64_t slot, const AttemptRecord& at) {
  const hid_t dxpl = h5_->dxpl.get();
  const std::int32_t run = at.run, outcome = at.outcome, rank = at.worker_rank;
  WriteRowSlab(h5_->Dataset("attempts/run"), H5T_NATIVE_INT32, dxpl, slot, &run, 1, "attempts/run");
  WriteRowSlab(h5_->Dataset("attempts/outcome"), H5T_NATIVE_INT32, dxpl, slot, &outcome, 1, "attempts/outcome");
  WriteRowSlab(h5_->Dataset("attempts/worker_rank"), H5T_NATIVE_INT32, dxpl, slot, &rank, 1, "attempts/worker_rank");
  const std::string reason = FixedString(at.reason, kReasonLength), host = FixedString(at.host, kHostLength);
  H5Handle reason_type = StringType(kReasonLength), host_type = StringType(kHostLength);
  WriteRowSlab(h5_->Dataset("attempts/reason"), reason_type.get(), dxpl, slot, reason.data(), 1, "attempts/reason");
  WriteRowSlab(h5_->Dataset("attempts/host"), host_type.get(), dxpl, slot, host.data(), 1, "attempts/host");
  WriteRowSlab(h5_->Dataset("attempts/start_time"), H5T_NATIVE_DOUBLE, dxpl, slot, &at.start_time, 1,
               "attempts/start_time");
  WriteRowSlab(h5_->Dataset("attempts/end_time"), H5T_NATIVE_DOUBLE, dxpl, slot, &at.end_time, 1, "attempts/end_time");
  WriteRowSlab(h5_->Dataset("attempts/wall_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &at.wall_s, 1, "attempts/wall_s");
  WriteRowSlab(h5_->Dataset("attempts/write_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &at.write_s, 1, "attempts/write_s");
  WriteRowSlab(h5_->Dataset("attempts/case_id"), H5T_NATIVE_INT64, dxpl, slot, &at.case_id, 1, "attempts/case_id");
}

void Archive::WriteAttemptOutcome(std::int64_t slot, int outcome, const std::string& reason) {
  const std::int32_t o = outcome;
  const std::string text = FixedString(reason, kReasonLength);
  H5Handle type = StringType(kReasonLength);
  WriteRowSlab(h5_->Dataset("attempts/reason"), type.get(), h5_->dxpl.get(), slot, text.data(), 1, "attempts/reason");
  WriteRowSlab(h5_->Dataset("attempts/outcome"), H5T_NATIVE_INT32, h5_->dxpl.get(), slot, &o, 1, "attempts/outcome");
}

void Archive::WriteRun(std::int64_t slot, const RunRecord& run) {
  const hid_t dxpl = h5_->dxpl.get();
  auto str = [&](const char* name, const std::string& s, std::size_t size) {
    const std::string fixed = FixedString(s, size);
    H5Handle type = StringType(size);
    WriteRowSlab(h5_->Dataset(name), type.get(), dxpl, slot, fixed.data(), 1, name);
  };
  str("runs/kind", run.kind, 16);
  str("runs/command", run.command, kCommandLength);
  str("runs/git_commit", run.git_commit, kHostLength);
  WriteRowSlab(h5_->Dataset("runs/start_time"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.start_time, 1, "runs/start_time");
  WriteRowSlab(h5_->Dataset("runs/end_time"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.end_time, 1, "runs/end_time");
  const std::int32_t ranks = run.ranks, code = run.exit_code;
  WriteRowSlab(h5_->Dataset("runs/ranks"), H5T_NATIVE_INT32, dxpl, slot, &ranks, 1, "runs/ranks");
  WriteRowSlab(h5_->Dataset("runs/exit_code"), H5T_NATIVE_INT32, dxpl, slot, &code, 1, "runs/exit_code");
  WriteRowSlab(h5_->Dataset("runs/setup_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.setup_s, 1, "runs/setup_s");
  WriteRowSlab(h5_->Dataset("runs/finalise_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.finalise_s, 1, "runs/finalise_s");
  WriteRowSlab(h5_->Dataset("runs/scheduler_busy_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.scheduler_busy_s, 1,
               "runs/scheduler_busy_s");
}

void Archive::WriteAggregates(const std::vector<Aggregate>& aggregates) {
  const std::size_t g = aggregates.size();
  auto write = [&](const char* name, hid_t type, const void* data) {
    CheckStatus(H5Dwrite(h5_->Dataset(name), type, H5S_ALL, H5S_ALL, h5_->dxpl.get(), data),
                std::string("write ") + name);
  };
  auto f64 = [&](const char* name, double Aggregate::*member) {
    std::vector<double> v(g);
    for (std::size_t k = 0; k < g; ++k) v[k] = aggregates[k].*member;
    write(name, H5T_NATIVE_DOUBLE, v.data());
  };
  auto i32 = [&](const char* name, int Aggregate::*member) {
    std::vector<std::int32_t> v(g);
    for (std::size_t k = 0; k < g; ++k) v[k] = aggregates[k].*member;
    write(name, H5T_NATIVE_INT32, v.data());
  };
  for (const auto& [name, member] : AggregateF64Columns()) f64(name, member);
  for (const auto& [name, member] : AggregateI32Columns()) i32(name, member);
}

void Archive::WriteAdaptiveRound(int round, const std::vector<AdaptiveDecision>& decisions) {
  const std::size_t g = decisions.size();
  const hid_t dxpl = h5_->dxpl.get();
  auto row = [&](const char* name, hid_t type, const void* data) { WriteRowSlab(h5_->Dataset(name), type, dxpl, round, data, g, name); };
  std::vector<std::int32_t> requested(g), decision(g), done(g), failed(g);
  std::vector<double> dzsem(g), isem(g);
  for (std::size_t k = 0; k < g; ++k) {
    requested[k] = decisions[k].requested;
    decision[k] = decisions[k].decision;
    done[k] = decisions[k].done;
    failed[k] = decisions[k].failed;
    dzsem[k] = decisions[k].delta_z_sem;
    isem[k] = decisions[k].I_sem;
  }
  row("adaptive/requested", H5T_NATIVE_INT32, requested.data());
  row("adaptive/done", H5T_NATIVE_INT32, done.data());
  row("adaptive/failed", H5T_NATIVE_INT32, failed.data());
  row("adaptive/delta_z_sem", H5T_NATIVE_DOUBLE, dzsem.data());
  row("adaptive/I_sem", H5T_NATIVE_DOUBLE, isem.data());
  // The decision last: a round whose decision column is written is complete.
  row("adaptive/decision", H5T_NATIVE_INT32, decision.data());
}

std::int64_t Archive::ReserveRows(std::int64_t free_attempts) {
  // Every rank computes the same sizes from the same file, so the collective extents agree.
  const std::int64_t first_free = FirstFreeAttempt();
  const std::int64_t need = first_free + free_attempts;
  const std::int64_t have = attempt_rows();
  if (need > have) {
    const hsize_t rows[1] = {static_cast<hsize_t>(need)};
    for (const Column& c : Columns()) {
      if (c.shape == ColumnShape::kAttempts) CheckStatus(H5Dset_extent(h5_->Dataset(c.name), rows), "extend attempts");
    }
  }
  // A run row is taken when its kind is non-empty.
  std::vector<std::string> kinds = ReadStrings(h5_->Dataset("runs/kind"), 16, h5_->dxpl.get());
  std::int64_t run = 0;
  while (run < static_cast<std::int64_t>(kinds.size()) && !kinds[static_cast<std::size_t>(run)].empty()) ++run;
  if (run >= static_cast<std::int64_t>(kinds.size())) {
    const hsize_t rows[1] = {static_cast<hsize_t>(run + 1)};
    for (const Column& c : Columns()) {
      if (c.shape == ColumnShape::kRuns) CheckStatus(H5Dset_extent(h5_->Dataset(c.name), rows), "extend runs");
    }
  }
  Flush();
  return run;
}

}  // namespace vibrobed::archive
