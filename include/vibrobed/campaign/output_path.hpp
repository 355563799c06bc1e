// Checks of an output archive path, made before any work (sweep --out, run --out).
#pragma once

#include <cstddef>
#include <string>

namespace vibrobed::campaign {

// Longest path of an archive, as given (HDF5 hands it to MPI-IO as it is).
// Open MPI 4.1's sharedfp/lockedfile component, queried inside MPI_File_open
// (so inside H5Fcreate and H5Fopen), writes "PATH.locktest.RANK" into a
// 256-byte buffer with sprintf: a longer path aborts every rank with "buffer
// overflow detected". For ARCHIVE.partial and ranks below 10^7 that leaves
// 256 - 1 - strlen(".locktest.") - 7 - strlen(".partial") = 230 bytes.
inline constexpr std::size_t kMaxArchivePathLength = 230;
// Longest file name of an archive: NAME_MAX (255) less ".partial" and the
// suffixes Open MPI's components add to it ("-JOBID-PID.lock", "_cid-C-P.sm").
inline constexpr std::size_t kMaxArchiveNameLength = 200;

// "" when `path` may be used as an output archive, else one line: empty path,
// a name or path above the limits, a leftover PATH.partial that is not a
// regular file.
std::string CheckOutputPath(const std::string& path);

}  // namespace vibrobed::campaign
