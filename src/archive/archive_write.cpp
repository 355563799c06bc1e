// Independent raw writes of one case's, attempt's or run's rows (any rank),
// rank 0's aggregates, and the collective growth of /attempts and /runs.
#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "archive_handles.hpp"
#include "bed_columns.hpp"
#include "column_storage.hpp"
#include "h5_util.hpp"
#include "schema.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/archive/bound_columns.hpp"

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

namespace {

template <class T>
hid_t NativeOf() {
  if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
  if constexpr (std::is_same_v<T, std::int64_t>) return H5T_NATIVE_INT64;
  if constexpr (std::is_same_v<T, std::int32_t>) return H5T_NATIVE_INT32;
  if constexpr (std::is_same_v<T, std::uint64_t>) return H5T_NATIVE_UINT64;
}

}  // namespace

void Archive::WriteResult(std::int64_t case_id, const CaseResult& r, int rank, const std::string& host,
                          double start_time, double end_time) {
  const hid_t dxpl = h5_->dxpl.get();
  auto write = [&](const char* name, hid_t type, const void* data, std::size_t count) {
    if (count > 0) WriteRowSlab(h5_->Dataset(name), type, dxpl, case_id, data, count, name);
  };
  auto f64 = [&](const char* name, double v) { write(name, H5T_NATIVE_DOUBLE, &v, 1); };
  auto row = [&](const char* name, std::span<const double> v) { write(name, H5T_NATIVE_DOUBLE, v.data(), v.size()); };
  // The attempt's own columns (the case's are the bound CaseResult fields below).
  const std::int32_t worker_rank = rank;
  write("cases/worker_rank", H5T_NATIVE_INT32, &worker_rank, 1);
  {
    const std::string h = FixedString(host, kHostLength);
    H5Handle type = StringType(kHostLength);
    write("cases/host", type.get(), h.data(), 1);
  }
  f64("cases/start_time", start_time);
  f64("cases/end_time", end_time);
  // A flow field of another grid than the archive's (a rerun with another cell) is left unwritten.
  const bool flow_fits = r.flow_nx == layout_.flow_nx && r.flow_nz == layout_.flow_nz;
  for (const ResultColumn& c : ResultColumns()) {
    if (!flow_fits && FindColumn(c.name).shape == ColumnShape::kCaseFlow) continue;
    std::visit(
        [&](auto get) {
          const auto v = get(r);
          using V = std::remove_const_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::span<const double>>) {
            row(c.name, v);
          } else {
            write(c.name, NativeOf<V>(), &v, 1);
          }
        },
        c.field);
  }
  if (layout_.schema_version >= kBedColumnsSince) ForEachBedValue(r, f64, row);
  WriteSnapshots(case_id, r);
  // The row checksum is written by WriteStatus, just before the status commits the row.
}

void Archive::WriteSnapshots(std::int64_t case_id, const CaseResult& r) {
  if (layout_.snapshot_frames <= 0 || r.snapshots.empty()) return;
  const hid_t dxpl = h5_->dxpl.get();
  auto row = [&](const char* name, const std::vector<double>& v) {
    if (!v.empty()) WriteRowSlab(h5_->Dataset(name), H5T_NATIVE_DOUBLE, dxpl, case_id, v.data(), v.size(), name);
  };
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
  for (const AggregateColumn& c : AggregateColumns()) {
    std::visit(
        [&](auto member) {
          using T = std::remove_cvref_t<decltype(aggregates[0].*member)>;
          using Stored = std::conditional_t<std::is_same_v<T, double>, double, std::int32_t>;
          std::vector<Stored> v(g);
          for (std::size_t k = 0; k < g; ++k) v[k] = aggregates[k].*member;
          write(c.name, NativeOf<Stored>(), v.data());
        },
        c.field);
  }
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
