// The campaign archive: one HDF5 file, every dataset created, allocated early
// and flushed collectively when the campaign starts, so that a kill -9 keeps
// every completed row. During the run only raw data is written, each worker
// writing its own case's rows independently. Schema: docs/ARCHIVE.md.
#pragma once

#include <mpi.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vibrobed/archive/archive_error.hpp"
#include "vibrobed/core/case_result.hpp"

namespace vibrobed::archive {

namespace detail {
// The open file, transfer property list and datasets (src/archive/archive_handles.hpp),
// behind a pointer so that HDF5 stays out of this header.
struct ArchiveHandles;
}  // namespace detail

inline constexpr const char* kFormatName = "vibrobed-archive";
inline constexpr int kSchemaVersion = 1;
inline constexpr std::size_t kReasonLength = 256;
inline constexpr std::size_t kHostLength = 64;
inline constexpr std::size_t kCommandLength = 1024;

// Shape of an archive, fixed at creation.
struct Layout {
  std::int64_t cases = 0;
  std::int64_t grid_points = 0;
  int replicas = 1;
  std::vector<std::string> axis_keys;
  int max_periods = 1;  // columns of the strobe series
  int max_window = 1;   // columns of the per-window-period series
  int flow_nx = 1, flow_nz = 1;
  int snapshot_frames = 0;  // 0: no snapshot datasets
  std::int64_t sub_particles = 0;
  std::int64_t attempt_capacity = 0;
};

// What is known about every case before it runs.
struct CasePlan {
  std::int64_t grid_index = 0;
  int replica = 0;
  std::uint64_t seed = 0;
  std::vector<double> params;           // one per axis
  double gamma = 0, omega = 0, dc = 0;  // effective scene values (NaN when no tube)
};

struct Provenance {
  std::string campaign_name;
  std::string campaign_text;
  std::string scene_text;
  std::string git_commit;
  bool git_dirty = false;
  std::string compiler, mpi_version, hdf5_version;
  std::uint64_t campaign_seed = 0;
};

struct AttemptRecord {
  std::int64_t case_id = -1;
  int run = 0;      // index into /runs
  int outcome = 0;  // CaseStatus
  std::string reason;
  int worker_rank = 0;
  std::string host;
  double start_time = 0, end_time = 0, wall_s = 0;
  double write_s = 0;  // archive writes of this attempt
};

struct RunRecord {
  std::string kind;  // sweep, resume, rerun, run
  std::string command;
  double start_time = 0, end_time = 0;
  int ranks = 1;
  std::string git_commit;
  int exit_code = -1;  // -1 while running
  double setup_s = 0, finalise_s = 0, scheduler_busy_s = 0;
};

// One row of the aggregates per grid point.
struct Aggregate {
  double delta_z_mean, delta_z_sd, delta_z_sem;
  int delta_z_n;
  double I_mean, I_sd, I_sem;
  int I_n;
  int done, failed;
};

// Summaries read back for aggregates, status and scheduling.
struct CaseSummary {
  std::vector<int> status;
  std::vector<std::int64_t> grid_index;
  std::vector<int> replica;
  std::vector<double> delta_z_mean, I;
  std::vector<std::string> reason;
  std::vector<std::vector<double>> params;  // [case][axis]
};

class Archive {
 public:
  // Collective over comm. Fails if the file exists.
  static Archive Create(const std::string& path, MPI_Comm comm, const Layout& layout, const Provenance& provenance,
                        const std::vector<CasePlan>& plans, const std::vector<std::vector<double>>& grid_params);
  // Collective over comm; validates format and schema (ArchiveError on mismatch).
  static Archive Open(const std::string& path, MPI_Comm comm);
  // Without MPI, read only (vibrobed status and tests).
  static Archive OpenReadOnly(const std::string& path);

  Archive(Archive&&) noexcept;
  Archive& operator=(Archive&&) noexcept;
  ~Archive();

  const Layout& layout() const { return layout_; }
  const std::string& path() const { return path_; }
  std::string ReadString(const std::string& dataset) const;
  std::string RootAttribute(const std::string& name) const;

  // Independent raw writes (any rank).
  void WriteRunning(std::int64_t case_id, int rank, const std::string& host, double start_time);
  // All result rows but the status; WriteStatus afterwards commits the case.
  void WriteResult(std::int64_t case_id, const CaseResult& result, int rank, const std::string& host, double start_time,
                   double end_time);
  void WriteStatus(std::int64_t case_id, CaseStatus status, const std::string& reason);
  void WriteAttempt(std::int64_t slot, const AttemptRecord& attempt);
  void WriteAttemptOutcome(std::int64_t slot, int outcome, const std::string& reason);
  void WriteRun(std::int64_t slot, const RunRecord& run);
  void WriteAggregates(const std::vector<Aggregate>& aggregates);

  // Collective: grow /attempts and /runs so at least `free_attempts` attempt
  // rows and one run row are free; returns the first free run row.
  std::int64_t ReserveRows(std::int64_t free_attempts);
  std::int64_t attempt_rows() const;
  std::int64_t run_rows() const;
  // First attempt row not yet used (fill value case_id = -1).
  std::int64_t FirstFreeAttempt() const;
  std::vector<std::int64_t> ReadAttemptCaseIds() const;
  std::vector<int> ReadAttemptOutcomes() const;

  CaseSummary ReadSummary() const;
  std::vector<int> ReadStatus() const;
  std::vector<Aggregate> ReadAggregates() const;
  std::vector<std::uint64_t> ReadStateHashes() const;
  std::vector<double> ReadColumn(const std::string& dataset) const;  // f64 [cases] or flattened

  // Collective: H5Fflush (all ranks must call).
  void Flush();
  // Collective.
  void Close();

 private:
  Archive();
  void OpenAllDatasets();
  void ReadLayout();

  std::string path_;
  Layout layout_;
  std::unique_ptr<detail::ArchiveHandles> h5_;  // null only when moved from
  bool parallel_ = false;
};

// Computes aggregates from a summary (over replicas that finished).
std::vector<Aggregate> ComputeAggregates(const CaseSummary& summary, std::int64_t grid_points);

}  // namespace vibrobed::archive
