// vibrobed extend ARCHIVE CAMPAIGN: grows an archive by more replicas, by new
// values appended to its axes, or both, without recomputing what is there.
// The grown archive is written beside the old one (ARCHIVE.extend.partial)
// with every existing row copied to the same index, then renamed over it: a
// kill before the rename leaves the old archive as it was, a kill after it
// leaves an archive whose new cases are pending, which resume finishes.
#include <boost/mpi/collectives.hpp>
#include <boost/serialization/string.hpp>
#include <boost/serialization/vector.hpp>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "archive_lock.hpp"
#include "campaign_plan.hpp"
#include "collective.hpp"
#include "execution.hpp"
#include "open_archive.hpp"
#include "signals.hpp"
#include "test_pause.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/campaign/build_info.hpp"
#include "vibrobed/campaign/output_path.hpp"
#include "vibrobed/campaign/runner.hpp"

namespace vibrobed::campaign {
namespace mpi = boost::mpi;
namespace fs = std::filesystem;

namespace {

struct Archived {
  std::string campaign_text, scene_text;
  std::vector<std::vector<double>> grid_params;
  std::vector<std::int64_t> grid_index;
  std::vector<int> replica;
  std::int64_t cases = 0, attempt_rows = 0, run_rows = 0;
};

// Rank 0: the archive validated read-only and the grown campaign checked
// against it; "" or the one-line reason.
std::string Validate(const std::string& path, const std::string& campaign_file, Archived& a,
                     std::string& grown_text) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "archive '" + path + "' does not exist or is not a regular file";
  // The grown file, PATH.extend.partial, is created through MPI-IO like a sweep's PATH.partial.
  const std::size_t limit = kMaxArchivePathLength + std::strlen(".partial") - std::strlen(".extend.partial");
  if (path.size() > limit) {
    return "the archive's path is " + std::to_string(path.size()) + " bytes long; extend's limit is " +
           std::to_string(limit) +
           " (Open MPI's shared-file locking overflows a buffer beyond it): use a shorter or relative path";
  }
  archive::Archive probe = archive::Archive::OpenReadOnly(path);
  if (probe.layout().schema_version < archive::kStableSeedsSchemaVersion) {
    return "archive '" + path + "' has schema version " + std::to_string(probe.layout().schema_version) +
           ": its case seeds are position-based, so it cannot be extended (rerun the campaign)";
  }
  a.campaign_text = probe.ReadString("provenance/campaign_text");
  a.scene_text = probe.ReadString("provenance/scene_text");
  const ExistingRows rows = ReadExistingRows(probe);
  a.grid_params = rows.grid_params;
  a.grid_index = rows.grid_index;
  a.replica = rows.replica;
  a.cases = probe.layout().cases;
  a.attempt_rows = probe.attempt_rows();
  a.run_rows = probe.run_rows();
  const scene::CampaignDef archived =
      scene::ParseCampaign(a.campaign_text, path + ":/provenance/campaign_text", a.scene_text);
  // The grown campaign is read as a file (limits, errors with its lines), then
  // planned on the archive's own scene text: the physics of every case stays.
  grown_text = scene::LoadCampaign(campaign_file).text;
  const scene::CampaignDef grown = scene::ParseCampaign(grown_text, campaign_file, a.scene_text);
  scene::CheckExtension(archived, grown);
  return "";
}

}  // namespace

int Extend(const mpi::communicator& comm, const std::string& path, const std::string& campaign_file,
           const RunnerOptions& options) {
  const auto invoked = Clock::now();
  InstallStopSignals();
  ArchiveLock lock, grown_lock;
  Archived a;
  std::string grown_text, error;
  if (comm.rank() == 0) {
    try {
      error = Validate(path, campaign_file, a, grown_text);
    } catch (const std::exception& e) {
      error = e.what();
    }
    if (error.empty()) lock.AcquireFile(path, path, error);
  }
  if (!AgreeOk(comm, error)) return kExitBadInput;
  mpi::broadcast(comm, grown_text, 0);
  mpi::broadcast(comm, a.scene_text, 0);
  mpi::broadcast(comm, a.grid_params, 0);
  mpi::broadcast(comm, a.grid_index, 0);
  mpi::broadcast(comm, a.replica, 0);
  mpi::broadcast(comm, a.cases, 0);
  mpi::broadcast(comm, a.attempt_rows, 0);
  mpi::broadcast(comm, a.run_rows, 0);

  const scene::CampaignDef grown = scene::ParseCampaign(grown_text, campaign_file, a.scene_text);
  const ExistingRows existing{a.grid_params, a.grid_index, a.replica};
  CampaignContext ctx = PlanCampaign(grown, &existing);
  const std::int64_t added = ctx.layout.cases - a.cases;
  if (added == 0) {
    if (comm.rank() == 0) std::fprintf(stderr, "vibrobed: extend: the campaign adds no case to '%s'\n", path.c_str());
    return kExitDone;
  }
  ctx.layout.attempt_capacity = std::max(ctx.layout.attempt_capacity, a.attempt_rows + 2 * added + 64);
  if (comm.rank() == 0) {
    error = CheckWritableTarget(path, EstimatedArchiveBytes(ctx.layout));
  }
  if (!AgreeOk(comm, error)) return kExitBadInput;

  const BuildInfo build = CurrentBuildInfo(true);
  const archive::Provenance prov{grown.name,     grown.text,        grown.scene_text,   build.git_commit,
                                 build.git_dirty, build.compiler,   build.mpi_version,  build.hdf5_version,
                                 grown.seed};
  const std::string partial = path + ".extend.partial";
  OrAbort(comm, [&] {
    if (comm.rank() == 0) {
      std::error_code ec;
      fs::remove_all(partial, ec);  // left by an extend killed before its rename
    }
    comm.barrier();
    archive::Archive next = archive::Archive::Create(partial, comm, ctx.layout, prov, ctx.plans, ctx.table.grid_params);
    next.GrowExtensible(a.attempt_rows, a.run_rows);
    if (comm.rank() == 0) next.CopyRowsFrom(path);
    next.Flush();
    TestPause("extend");
    next.Close();
    comm.barrier();
    if (comm.rank() == 0) {
      // The grown file's own lock before it takes the name; the old inode stays
      // locked until it is gone, so no other writer gets in between.
      std::string lock_error;
      if (!grown_lock.AcquireFile(partial, path, lock_error)) throw archive::ArchiveError(lock_error);
      fs::rename(partial, path);  // atomic: the old archive or the grown one
    }
    comm.barrier();
  });
  archive::Archive archive = archive::Archive::Open(path, comm);
  const std::vector<std::int64_t> todo = UnfinishedCasesRepaired(comm, archive);
  if (comm.rank() == 0) {
    std::fprintf(stderr, "vibrobed: extend: '%s' grows from %lld to %lld cases (%lld grid points)\n", path.c_str(),
                 static_cast<long long>(a.cases), static_cast<long long>(ctx.layout.cases),
                 static_cast<long long>(ctx.layout.grid_points));
  }
  return Execute(comm, ctx, archive, todo, "extend", options, invoked);
}

std::string PreflightExtend(const std::string& archive_path, const std::string& campaign_file) {
  try {
    Archived a;
    std::string grown_text;
    if (std::string error = Validate(archive_path, campaign_file, a, grown_text); !error.empty()) return error;
    ArchiveLock lock;  // held by another writer: refused here too; released on return
    if (std::string error; !lock.AcquireFile(archive_path, archive_path, error)) return error;
    const scene::CampaignDef grown = scene::ParseCampaign(grown_text, campaign_file, a.scene_text);
    const ExistingRows existing{a.grid_params, a.grid_index, a.replica};
    CampaignContext ctx = PlanCampaign(grown, &existing);
    const std::int64_t added = ctx.layout.cases - a.cases;
    if (added == 0) return "";  // not a refusal: Extend reports that nothing is added
    ctx.layout.attempt_capacity = std::max(ctx.layout.attempt_capacity, a.attempt_rows + 2 * added + 64);
    return CheckWritableTarget(archive_path, EstimatedArchiveBytes(ctx.layout));
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace vibrobed::campaign
