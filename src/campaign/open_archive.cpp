#include "open_archive.hpp"

#include <boost/mpi/collectives.hpp>
#include <filesystem>

#include "collective.hpp"
#include "execution.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::campaign {
namespace mpi = boost::mpi;
namespace fs = std::filesystem;

namespace {

// Opens an existing archive for resume or rerun: validated read-only on rank 0
// first, so a foreign or broken file is never opened for writing.
std::optional<archive::Archive> OpenExisting(const mpi::communicator& comm, const std::string& path, ArchiveLock& lock,
                                             std::string& campaign_text, std::string& scene_text,
                                             std::string& campaign_name) {
  std::string error;
  if (comm.rank() == 0) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      error = fs::exists(path + ".partial", ec)
                  ? "archive '" + path + "' was never completed (its creation was interrupted): run the sweep again"
                  : "archive '" + path + "' does not exist";
    } else {
      // Validate before locking, so no lock file is ever made next to a foreign file.
      try {
        archive::Archive probe = archive::Archive::OpenReadOnly(path);
        campaign_text = probe.ReadString("provenance/campaign_text");
        scene_text = probe.ReadString("provenance/scene_text");
        campaign_name = probe.RootAttribute("campaign_name");
        if (probe.layout().schema_version < archive::kSchemaVersion) {
          error = "archive '" + path + "' has schema version " + std::to_string(probe.layout().schema_version) +
                  ": its cases have position-based seeds, so this vibrobed (schema " +
                  std::to_string(archive::kSchemaVersion) +
                  ") does not continue it; read it with 'vibrobed status' or rerun the campaign (docs/ARCHIVE.md)";
        }
      } catch (const std::exception& e) {
        error = e.what();
      }
      if (error.empty()) lock.Acquire(path, error);
    }
  }
  if (!AgreeOk(comm, error)) return std::nullopt;
  mpi::broadcast(comm, campaign_text, 0);
  mpi::broadcast(comm, scene_text, 0);
  mpi::broadcast(comm, campaign_name, 0);
  return archive::Archive::Open(path, comm);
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

namespace {

std::optional<CampaignContext> ContextFromArchive(const mpi::communicator& comm, const std::string& path,
                                                  const std::string& campaign_text, const std::string& scene_text,
                                                  const archive::Archive& archive) {
  std::string error;
  std::optional<CampaignContext> ctx;
  try {
    const scene::CampaignDef def = scene::ParseCampaign(campaign_text, path + ":/provenance/campaign_text", scene_text);
    const ExistingRows existing = ReadExistingRows(archive);
    ctx = PlanCampaign(def, &existing);
    if (ctx->layout.cases != archive.layout().cases || ctx->layout.axis_keys != archive.layout().axis_keys) {
      error = "archive '" + path + "' does not match its own campaign text (" + std::to_string(archive.layout().cases) +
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
                         std::optional<archive::Archive>& archive, std::optional<CampaignContext>& ctx) {
  std::string campaign_text, scene_text, name;
  archive = OpenExisting(comm, path, lock, campaign_text, scene_text, name);
  if (!archive) return false;
  ctx = ContextFromArchive(comm, path, campaign_text, scene_text, *archive);
  return ctx.has_value();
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
