// vibrobed verify ARCHIVE: every committed (done or failed) case row checked
// against the checksum written with it. No MPI. Exit 0 clean, 5 when rows do
// not match (one line each on stdout), 2 when the file is not a sound archive.
#include <cstdio>

#include "commands.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/campaign/runner.hpp"

namespace vibrobed::app {

int VerifyArchive(const std::string& path) {
  try {
    const archive::Archive a = archive::Archive::OpenReadOnly(path);
    if (!a.HasRowChecksums()) {
      std::fprintf(stderr, "vibrobed: '%s' (schema version %d) has no row checksums: nothing to verify\n",
                   path.c_str(), a.layout().schema_version);
      return campaign::kExitBadInput;
    }
    const std::vector<std::int64_t> bad = a.CorruptRows();
    const std::vector<int> status = a.ReadStatus();
    std::size_t committed = 0;
    for (int s : status) {
      committed += s == static_cast<int>(CaseStatus::kDone) || s == static_cast<int>(CaseStatus::kFailed);
    }
    for (std::int64_t c : bad) {
      std::printf("%s: case %lld: its data no longer match its row checksum (vibrobed rerun --corrupt recomputes it)\n",
                  path.c_str(), static_cast<long long>(c));
    }
    std::fprintf(stderr, "vibrobed: verify '%s': %zu of %zu committed case rows match their checksums\n", path.c_str(),
                 committed - bad.size(), committed);
    return bad.empty() ? campaign::kExitDone : kExitCorruptRows;
  } catch (const archive::ArchiveError& e) {
    std::fprintf(stderr, "vibrobed: %s\n", e.what());
    return campaign::kExitBadInput;
  }
}

}  // namespace vibrobed::app
