// Resume and rerun start from an existing archive: validated read-only on rank 0
// before anything is locked or opened for writing, then opened on every rank and
// its own campaign text re-planned; attempts a killed job left behind are repaired.
#pragma once

#include <boost/mpi/communicator.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "archive_lock.hpp"
#include "campaign_plan.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::campaign {

// A command's own check of its arguments against the archive's campaign: "" or
// the reason to refuse (may also throw, e.g. WhereError). Runs before the lock.
using CommandCheck = std::function<std::string(CampaignContext&)>;

// Collective. False (the reason printed by rank 0) when the archive is missing,
// not a regular file, foreign, corrupt, does not match its own campaign text,
// fails `check`, or is locked. Everything is validated read-only first; the
// lock (on the file's identity) is taken last, so a refusal changes nothing.
// With `corrupt_rows`, also the committed rows whose checksum does not match.
bool OpenCampaignArchive(const boost::mpi::communicator& comm, const std::string& path, ArchiveLock& lock,
                         std::optional<archive::Archive>& archive, std::optional<CampaignContext>& ctx,
                         const CommandCheck& check = {}, std::vector<std::int64_t>* corrupt_rows = nullptr);

// OpenCampaignArchive's checks on one process without MPI (a singleton's
// pre-flight), the lock only tried and released: "" or the reason; `check` may throw.
std::string CheckCampaignArchive(const std::string& path, const CommandCheck& check = {});

// The case rows of an archive, for planning its campaign in the same order.
ExistingRows ReadExistingRows(const archive::Archive& archive);

// Collective: the pending and running cases (resume and extend run them), after
// rank 0 has repaired the attempts a killed job left (RepairAttempts).
std::vector<std::int64_t> UnfinishedCasesRepaired(const boost::mpi::communicator& comm, archive::Archive& archive);

// Attempts left "running" by a killed job, and "done" attempts whose case never
// committed, become interrupted: every case then has at most one done attempt.
void RepairAttempts(archive::Archive& archive);

}  // namespace vibrobed::campaign
