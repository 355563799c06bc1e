#include "open_archive.hpp"

#include <sys/stat.h>

#include <boost/mpi/collectives.hpp>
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
};

bool ProbeExisting(const mpi::communicator& comm, const std::string& path, bool want_corrupt, Probe& probe) {
  std::string error;
  if (comm.rank() == 0) {
    struct stat st {};
    std::error_code ec;
    if (path.size() > kMaxArchivePathLength + std::strlen(".partial")) {  // MPI-IO would abort opening it
      error = "the archive's path is " + std::to_string(path.size()) + " bytes long; the limit is " +
              std::to_string(kMaxArchivePathLength + std::strlen(".partial")) +
              " (Open MPI's shared-file locking overflows a buffer beyond it): use a shorter or relative path";
    } else if (::stat(path.c_str(), &st) != 0) {
      error = fs::exists(path + ".partial", ec)
                  ? "archive '" + path + "' was never completed (its creation was interrupted): run the sweep again"
                  : "archive '" + path + "' does not exist";
    } else if (!S_ISREG(st.st_mode)) {
      error = "archive '" + path + "' is not a regular file";
    } else {
      try {
        archive::Archive a = archive::Archive::OpenReadOnly(path);
        probe.campaign_text = a.ReadString("provenance/campaign_text");
        probe.scene_text = a.ReadString("provenance/scene_text");
        probe.campaign_name = a.RootAttribute("campaign_name");
        probe.cases = a.layout().cases;
        for (const auto& key : a.layout().axis_keys) probe.axes += key + "\n";
        if (want_corrupt) probe.corrupt_rows = a.CorruptRows();
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
  }
  if (!AgreeOk(comm, error)) return false;
  mpi::broadcast(comm, probe.campaign_text, 0);
  mpi::broadcast(comm, probe.scene_text, 0);
  mpi::broadcast(comm, probe.campaign_name, 0);
  mpi::broadcast(comm, probe.axes, 0);
  mpi::broadcast(comm, probe.cases, 0);
  auto n = static_cast<long long>(probe.corrupt_rows.size());
  mpi::broadcast(comm, n, 0);
  probe.corrupt_rows.resize(static_cast<std::size_t>(n));
  if (n > 0) mpi::broadcast(comm, probe.corrupt_rows.data(), static_cast<int>(n), 0);
  return true;
}

std::optional<CampaignContext> ContextFromProbe(const mpi::communicator& comm, const std::string& path,
                                                const Probe& probe) {
  std::string error;
  std::optional<CampaignContext> ctx;
  try {
    const scene::CampaignDef def =
        scene::ParseCampaign(probe.campaign_text, path + ":/provenance/campaign_text", probe.scene_text);
    ctx = PlanCampaign(def);
    std::string axes;
    for (const auto& key : ctx->layout.axis_keys) axes += key + "\n";
    if (ctx->layout.cases != probe.cases || axes != probe.axes) {
      error = "archive '" + path + "' does not match its own campaign text (" + std::to_string(probe.cases) +
              " cases in the file, " + std::to_string(ctx->layout.cases) + " from the campaign)";
    }
  } catch (const std::exception& e) {
    error = std::string("archive '") + path + "': its campaign no longer parses: " + e.what();
  }
  if (comm.rank() != 0) error.clear();
  if (!AgreeOk(comm, error)) return std::nullopt;
  return ctx;
}

}  // namespace

bool OpenCampaignArchive(const mpi::communicator& comm, const std::string& path, ArchiveLock& lock,
                         std::optional<archive::Archive>& archive, std::optional<CampaignContext>& ctx,
                         const CommandCheck& check, std::vector<std::int64_t>* corrupt_rows) {
  Probe probe;
  if (!ProbeExisting(comm, path, corrupt_rows != nullptr, probe)) return false;
  ctx = ContextFromProbe(comm, path, probe);
  if (!ctx) return false;
  if (corrupt_rows) *corrupt_rows = probe.corrupt_rows;
  // The command's own arguments (rerun's case ids and --where) before the lock:
  // a refused command leaves no trace.
  std::string error = check ? check(*ctx) : std::string();
  if (comm.rank() != 0) error.clear();
  if (!AgreeOk(comm, error)) return false;
  if (comm.rank() == 0) lock.AcquireFile(path, path, error);
  if (!AgreeOk(comm, error)) return false;
  archive = archive::Archive::Open(path, comm);
  return true;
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

}  // namespace vibrobed::campaign
