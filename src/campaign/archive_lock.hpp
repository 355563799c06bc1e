// An advisory lock next to the archive: a second sweep on the same file refuses.
#pragma once

#include <string>

namespace vibrobed::campaign {

class ArchiveLock {
 public:
  ArchiveLock() = default;
  ArchiveLock(const ArchiveLock&) = delete;
  ArchiveLock& operator=(const ArchiveLock&) = delete;
  ~ArchiveLock();

  // Takes `archive_path`.lock (flock, not blocking); on failure sets `error`.
  bool Acquire(const std::string& archive_path, std::string& error);

 private:
  int fd_ = -1;
};

}  // namespace vibrobed::campaign
