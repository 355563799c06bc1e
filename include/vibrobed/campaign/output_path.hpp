// Checks of an output archive path, made before any work (sweep --out, run --out).
#pragma once

#include <cstddef>
#include <string>

namespace vibrobed::campaign {

// Longest file name of an archive. HDF5 opens ARCHIVE.partial through MPI-IO,
// and Open MPI's shared-file-pointer components name their own files after it:
// sharedfp/lockedfile "NAME-JOBID-PID.lock" next to it, sharedfp/sm
// "NAME_cid-CID-PID.sm" in the session directory (up to 29 more bytes). Beyond
// NAME_MAX (255) that open fails and Open MPI aborts the job inside H5Fcreate,
// so the name is limited to 255 - 29 - strlen(".partial") - margin.
inline constexpr std::size_t kMaxArchiveNameLength = 200;
// Longest absolute path of an archive (PATH_MAX 4096 less room for the same suffixes).
inline constexpr std::size_t kMaxArchivePathLength = 4000;

// "" when `path` may be used as an output archive, else one line: empty path,
// a name or absolute path above the limits, a directory component longer than
// NAME_MAX, a leftover PATH.partial that is not a regular file.
std::string CheckOutputPath(const std::string& path);

}  // namespace vibrobed::campaign
