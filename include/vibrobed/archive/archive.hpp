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
inline constexpr int kSchemaVersion = 4;
// The first schema whose case seeds derive from the case's parameters, not its
// position: older archives are read, never continued or extended.
inline constexpr int kStableSeedsSchemaVersion = 2;
inline constexpr std::size_t kReasonLength = 256;
inline constexpr std::size_t kHostLength = 64;
inline constexpr std::size_t kCommandLength = 1024;
inline constexpr const char* kRowChecksumColumn = "cases/row_checksum";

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
  int adaptive_rounds = 0;  // rows of /adaptive; 0: not an adaptive campaign
  int schema_version = kSchemaVersion;  // of the file (older ones are read, never written)
};

// What is known about every case before it runs.
struct CasePlan {
  std::int64_t grid_index = 0;
  int replica = 0;
  std::uint64_t seed = 0;
  std::vector<double> params;           // one per axis
  double gamma = 0, omega = 0, dc = 0;  // effective scene values (NaN when no tube)
  bool reserved = false;                // adaptive: not requested yet (status 4)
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
// The checks of a grid point (docs/STATISTICS.md 2), bits of Aggregate::flags.
enum AggregateFlag : int {
  kAggregateTrusted = 0,
  kAggregateFailures = 1 << 0,      // failure fraction above kFailureFractionFlag
  kAggregateDrift = 1 << 1,         // the replicas' window halves disagree (delta z or I)
  kAggregateMemory = 1 << 2,        // the memory slope is significant
  kAggregateTargetMissed = 1 << 3,  // adaptive: stopped above the sem target
  kAggregateFewReplicas = 1 << 4,   // fewer than 3 done replicas
  kAggregateModified = 1 << 5,      // a done replica ran with a physics override (cases/modified)
};
inline constexpr double kFailureFractionFlag = 0.1;
inline constexpr double kAggregateSignificance = 0.01;  // p below: drift or memory

struct Aggregate {
  double delta_z_mean = 0, delta_z_sd = 0, delta_z_sem = 0;
  int delta_z_n = 0;
  double I_mean = 0, I_sd = 0, I_sem = 0;
  int I_n = 0;
  int done = 0, failed = 0;
  int requested = 0;  // replicas requested (not reserved)
  double failure_fraction = 0;
  int nonstationary = 0;  // done replicas with a stationarity flag
  double delta_z_halves_p = 0, I_halves_p = 0;
  double memory_slope = 0, memory_slope_se = 0, memory_p = 0;
  // Noise floor of I and the model-limit monitors (schema 3, NaN before).
  double I_noise_floor_mean = 0, I_excess_mean = 0, I_excess_sem = 0;
  double folded_fraction_mean = 0, containment_per_period_mean = 0;
  int flags = 0;  // AggregateFlag bits
};

// One grid point's adaptive decision after a round (/adaptive, docs/STATISTICS.md 3).
enum class AdaptiveOutcome : int { kNotReached = -1, kStart = 0, kMore = 1, kTargetMet = 2, kMaxReplicas = 3, kFailureLimit = 4 };
struct AdaptiveDecision {
  int requested = 0;
  int decision = static_cast<int>(AdaptiveOutcome::kNotReached);
  int done = 0, failed = 0;
  double delta_z_sem = 0, I_sem = 0;
};

// Names of the set bits of Aggregate::flags ("failures", "drift", ...).
std::vector<std::string> AggregateFlagNames(int flags);

// Summaries read back for aggregates, status and scheduling.
struct CaseSummary {
  std::vector<int> status;
  std::vector<std::int64_t> grid_index;
  std::vector<int> replica;
  std::vector<double> delta_z_mean, I;
  std::vector<double> initial_delta_z, delta_z_halves_diff, I_period_halves_diff;  // NaN in schema-1 archives
  std::vector<double> I_noise_floor, folded_fraction, containment_per_period;    // NaN before schema 3
  std::vector<int> stationarity_flags;
  std::vector<int> modified;  // cases/modified: 1 when a physics override was applied
  std::vector<std::string> reason;
  std::vector<std::vector<double>> params;  // [case][axis]
};

// The status and reason a row is about to be committed with (its checksum covers them).
struct RowCommit {
  CaseStatus status = CaseStatus::kPending;
  std::string reason;
};

// The per-case datasets cases/row_checksum covers, in the order they are hashed.
std::vector<std::string> RowChecksumColumns(const Layout& layout);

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
  // All result rows but the status; WriteStatus afterwards commits the case
  // (and, for done or failed, writes the row's checksum just before).
  void WriteResult(std::int64_t case_id, const CaseResult& result, int rank, const std::string& host, double start_time,
                   double end_time);
  void WriteStatus(std::int64_t case_id, CaseStatus status, const std::string& reason);
  // cases/modified of one case (rerun --set with --allow-physics-change).
  void WriteModified(std::int64_t case_id, bool modified);
  // FNV-1a of rows [first, first + count) as stored; with `commit` (count 1), as
  // they will be once that status and reason are written.
  std::vector<std::uint64_t> RowChecksums(std::int64_t first, std::int64_t count, const RowCommit* commit) const;
  void WriteRowChecksum(std::int64_t case_id, const RowCommit& commit);
  void ClearRowChecksum(std::int64_t case_id);  // an uncommitted row has none (0)
  bool HasRowChecksums() const;  // false for schema-1 files
  // Committed (done or failed) rows whose data no longer match their checksum,
  // and uncommitted rows that carry one (a status damaged from done or failed).
  std::vector<std::int64_t> CorruptRows() const;
  void WriteAttempt(std::int64_t slot, const AttemptRecord& attempt);
  void WriteAttemptOutcome(std::int64_t slot, int outcome, const std::string& reason);
  void WriteRun(std::int64_t slot, const RunRecord& run);
  void WriteAggregates(const std::vector<Aggregate>& aggregates);
  // Rank 0: the decisions of one round, one per grid point (row `round` of /adaptive).
  void WriteAdaptiveRound(int round, const std::vector<AdaptiveDecision>& decisions);
  // [round][grid point]; rounds not reached have decision kNotReached.
  std::vector<std::vector<AdaptiveDecision>> ReadAdaptive() const;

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

  // vibrobed extend. Collective: /attempts and /runs grown to at least these rows.
  void GrowExtensible(std::int64_t attempt_rows, std::int64_t run_rows);
  // Rank 0 alone: every case row, attempt and run of the archive at `old_path`
  // copied to the same index here (every dataset here at least as large).
  void CopyRowsFrom(const std::string& old_path);

  // Collective: H5Fflush (all ranks must call).
  void Flush();
  // Collective.
  void Close();

 private:
  Archive();
  void OpenAllDatasets();
  void ReadLayout();
  void ReadLayoutAttributes();
  // WriteResult's snapshot rows (frames beyond the layout's are dropped, short ones NaN-padded).
  void WriteSnapshots(std::int64_t case_id, const CaseResult& result);

  std::string path_;
  Layout layout_;
  std::unique_ptr<detail::ArchiveHandles> h5_;  // null only when moved from
  bool parallel_ = false;
};

// Computes aggregates from a summary (over replicas that finished).
std::vector<Aggregate> ComputeAggregates(const CaseSummary& summary, std::int64_t grid_points);

}  // namespace vibrobed::archive
