#include "open_archive.hpp"

#include <sys/stat.h>

#include <boost/mpi/collectives.hpp>
#include <boost/serialization/string.hpp>
#include <boost/serialization/vector.hpp>
#include <cstring>
#include <filesystem>

#include "collective.hpp"
#include "execution.hpp"
#include "vibrobed/campaign/output_path.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::campaign {
namespace mpi = boost::mpi;
namespace fs = std::filesystem;

namespace {

// What rank 0 reads from the archive, read-only, before anything is locked or
// opened for writing: a foreign, broken or special file is refused untouched.
struct Probe {
  std::string campaign_text, scene_text, campaign_name, axes;
  std::int64_t cases = 0;
  std::vector<std::int64_t> corrupt_rows;
  ExistingRows rows;  // the archive's rows, so it is planned in their order
};

std::string ProbeOnRankZero(const std::string& path, bool want_corrupt, Probe& probe) {
  struct stat st {};
  std::error_code ec;
  if (path.size() > kMaxArchivePathLength + std::strlen(".partial")) {  // MPI-IO would abort opening it
    return "the archive's path is " + std::to_string(path.size()) + " bytes long; the limit is " +
           std::to_string(kMaxArchivePathLength + std::strlen(".partial")) +
           " (Open MPI's shared-file locking overflows a buffer beyond it): use a shorter or relative path";
  }
  if (::stat(path.c_str(), &st) != 0) {
    return fs::exists(path + ".partial", ec)
               ? "archive '" + path + "' was never completed (its creation was interrupted): run the sweep again"
               : "archive '" + path + "' does not exist";
  }
  if (!S_ISREG(st.st_mode)) return "archive '" + path + "' is not a regular file";
  try {
    archive::Archive a = archive::Archive::OpenReadOnly(path);
    if (a.layout().schema_version < archive::kStableSeedsSchemaVersion) {
      return "archive '" + path + "' has schema version " + std::to_string(a.layout().schema_version) +
             ": its cases have position-based seeds, so this vibrobed (schema " +
             std::to_string(archive::kSchemaVersion) +
             ") does not continue it; read it with 'vibrobed status' or rerun the campaign (docs/ARCHIVE.md)";
    }
    probe.campaign_text = a.ReadString("provenance/campaign_text");
    probe.scene_text = a.ReadString("provenance/scene_text");
    probe.campaign_name = a.RootAttribute("campaign_name");
    probe.cases = a.layout().cases;
    for (const auto& key : a.layout().axis_keys) probe.axes += key + "\n";
    if (want_corrupt) probe.corrupt_rows = a.CorruptRows();
    probe.rows = ReadExistingRows(a);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

bool ProbeExisting(const mpi::communicator& comm, const std::string& path, bool want_corrupt, Probe& probe) {
  std::string error;
  if (comm.rank() == 0) error = ProbeOnRankZero(path, want_corrupt, probe);
  if (!AgreeOk(comm, error)) return false;
  mpi::broadcast(comm, probe.campaign_text, 0);
  mpi::broadcast(comm, probe.scene_text, 0);
  mpi::broadcast(comm, probe.campaign_name, 0);
  mpi::broadcast(comm, probe.axes, 0);
  mpi::broadcast(comm, probe.cases, 0);
  mpi::broadcast(comm, probe.corrupt_rows, 0);
  mpi::broadcast(comm, probe.rows.grid_params, 0);
  mpi::broadcast(comm, probe.rows.grid_index, 0);
  mpi::broadcast(comm, probe.rows.replica, 0);
  return true;
}

// The archive's own campaign text planned on its rows: "" or the reason.
std::string PlanFromProbe(const std::string& path, const Probe& probe, std::optional<CampaignContext>& ctx) {
  std::string error;
  try {
    const scene::CampaignDef def =
        scene::ParseCampaign(probe.campaign_text, path + ":/provenance/campaign_text", probe.scene_text);
    ctx = PlanCampaign(def, &probe.rows);
    std::string axes;
    for (const auto& key : ctx->layout.axis_keys) axes += key + "\n";
    if (ctx->layout.cases != probe.cases || axes != probe.axes) {
      error = "archive '" + path + "' does not match its own campaign text (" + std::to_string(probe.cases) +
              " cases in the file, " + std::to_string(ctx->layout.cases) + " from the campaign)";
    }
  } catch (const std::exception& e) {
    error = std::string("archive '") + path + "': its campaign no longer parses: " + e.what();
  }
  return error;
}

std::optional<CampaignContext> ContextFromProbe(const mpi::communicator& comm, const std::string& path,
                                                const Probe& probe) {
  std::optional<CampaignContext> ctx;
  std::string error = PlanFromProbe(path, probe, ctx);
  if (comm.rank() != 0) error.clear();
  if (!AgreeOk(comm, error)) return std::nullopt;
  return ctx;
}

}  // namespace

ExistingRows ReadExistingRows(const archive::Archive& archive) {
  ExistingRows rows;
  const archive::CaseSummary summary = archive.ReadSummary();
  rows.grid_index = summary.grid_index;
  rows.replica = summary.replica;
  const std::size_t axes = archive.layout().axis_keys.size();
  const std::vector<double> flat = archive.ReadColumn("grid/params");
  const std::size_t width = std::max<std::size_t>(1, axes);
  for (std::int64_t g = 0; g < archive.layout().grid_points; ++g) {
    const auto first = flat.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(g) * width);
    rows.grid_params.emplace_back(first, first + static_cast<std::ptrdiff_t>(axes));
  }
  return rows;
}

bool OpenCampaignArchive(const mpi::communicator& comm, const std::string& path, ArchiveLock& lock,
                         std::optional<archive::Archive>& archive, std::optional<CampaignContext>& ctx,
                         const CommandCheck& check, std::vector<std::int64_t>* corrupt_rows) {
  Probe probe;
  if (!ProbeExisting(comm, path, corrupt_rows != nullptr, probe)) return false;
  ctx = ContextFromProbe(comm, path, probe);
  if (!ctx) return false;
  if (corrupt_rows) *corrupt_rows = probe.corrupt_rows;
  // The command's own arguments (rerun's case ids, --where and --set) before the
  // lock: a refused command leaves no trace.
  std::string error;
  try {
    error = check ? check(*ctx) : std::string();
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (comm.rank() != 0) error.clear();
  if (!AgreeOk(comm, error)) return false;
  if (comm.rank() == 0) lock.AcquireFile(path, path, error);
  if (!AgreeOk(comm, error)) return false;
  archive = archive::Archive::Open(path, comm);
  return true;
}

std::string CheckCampaignArchive(const std::string& path, const CommandCheck& check) {
  Probe probe;
  if (std::string error = ProbeOnRankZero(path, false, probe); !error.empty()) return error;
  std::optional<CampaignContext> ctx;
  if (std::string error = PlanFromProbe(path, probe, ctx); !error.empty()) return error;
  std::string error = check ? check(*ctx) : std::string();
  ArchiveLock lock;  // held by another writer: refused here too; released on return
  if (error.empty()) lock.AcquireFile(path, path, error);
  return error;
}

void RepairAttempts(archive::Archive& archive) {
  const std::vector<std::int64_t> ids = archive.ReadAttemptCaseIds();
  const std::vector<int> outcomes = archive.ReadAttemptOutcomes();
  const std::vector<int> status = archive.ReadStatus();
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] < 0) continue;
    const int case_status = status[static_cast<std::size_t>(ids[k])];
    const bool stale_running = outcomes[k] == static_cast<int>(CaseStatus::kRunning);
    const bool uncommitted = outcomes[k] == static_cast<int>(CaseStatus::kDone) && case_status != outcomes[k];
    if (stale_running || uncommitted) {
      archive.WriteAttemptOutcome(static_cast<std::int64_t>(k), kAttemptInterrupted, "interrupted (job ended)");
    }
  }
}

std::vector<std::int64_t> UnfinishedCasesRepaired(const mpi::communicator& comm, archive::Archive& archive) {
  const std::vector<int> status = archive.ReadStatus();
  std::vector<std::int64_t> todo;
  for (std::size_t c = 0; c < status.size(); ++c) {
    if (status[c] == static_cast<int>(CaseStatus::kPending) || status[c] == static_cast<int>(CaseStatus::kRunning)) {
      todo.push_back(static_cast<std::int64_t>(c));
    }
  }
  comm.barrier();
  if (comm.rank() == 0) OrAbort(comm, [&] { RepairAttempts(archive); });
  comm.barrier();
  return todo;
}

}  // namespace vibrobed::campaign
