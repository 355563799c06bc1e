#include "archive_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace vibrobed::campaign {

bool ArchiveLock::Acquire(const std::string& archive_path, std::string& error) {
  const std::string path = archive_path + ".lock";
  fd_ = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    error = "cannot create lock file '" + path + "'";
    return false;
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    error = "archive '" + archive_path + "' is in use by another vibrobed run (lock '" + path + "' is held)";
    ::close(fd_);
    fd_ = -1;
    return false;
  }
  return true;
}

ArchiveLock::~ArchiveLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace vibrobed::campaign
