// Who may write an archive: one sweep, resume or rerun at a time, decided by
// the file's identity (its device and inode), not by the path it was named by,
// so a symbolic or hard link to the archive does not let a second writer in.
// docs/RELIABILITY.md "One writer" says which locks and how they behave on NFS
// and Lustre.
#pragma once

#include <string>

namespace vibrobed::campaign {

class ArchiveLock {
 public:
  ArchiveLock() = default;
  ArchiveLock(const ArchiveLock&) = delete;
  ArchiveLock& operator=(const ArchiveLock&) = delete;
  ~ArchiveLock();

  // Before the archive exists (a sweep): an exclusive flock, not blocking, on
  // NAME.lock in the archive's real directory (symbolic links resolved), so two
  // sweeps naming one new file by different paths exclude each other.
  bool AcquireForCreate(const std::string& archive_path, std::string& error);

  // An existing archive (`file`, shown as `shown`): an exclusive open-file-
  // description lock (fcntl F_OFD_SETLK) on one byte far beyond the data of the
  // file itself. It belongs to the inode, so it holds through every link and
  // through the sweep's rename of ARCHIVE.partial; it lies outside any range
  // MPI-IO locks, and Linux keeps it apart from HDF5's own flock. Refuses a file
  // that is not a regular file, or that cannot be opened for writing.
  bool AcquireFile(const std::string& file, const std::string& shown, std::string& error);

 private:
  int create_fd_ = -1;
  int file_fd_ = -1;
};

// The byte of the archive the OFD lock covers (2^62: no archive gets there).
inline constexpr long long kArchiveLockOffset = 1LL << 62;

}  // namespace vibrobed::campaign
