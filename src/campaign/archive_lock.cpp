#include "archive_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace vibrobed::campaign {
namespace fs = std::filesystem;

namespace {

std::string InUse(const std::string& shown) {
  return "archive '" + shown + "' is in use by another vibrobed run";
}

}  // namespace

bool ArchiveLock::AcquireForCreate(const std::string& archive_path, std::string& error) {
  const fs::path p(archive_path);
  std::error_code ec;
  const fs::path dir = fs::canonical(p.has_parent_path() ? p.parent_path() : fs::path("."), ec);
  if (ec) {
    error = "cannot resolve the directory of '" + archive_path + "'";
    return false;
  }
  const std::string path = (dir / p.filename()).string() + ".lock";
  create_fd_ = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC | O_NONBLOCK | O_NOFOLLOW, 0644);
  if (create_fd_ < 0) {
    error = "cannot create lock file '" + path + "'";
    return false;
  }
  if (::flock(create_fd_, LOCK_EX | LOCK_NB) != 0) {
    error = InUse(archive_path) + " (lock '" + path + "' is held)";
    ::close(create_fd_);
    create_fd_ = -1;
    return false;
  }
  return true;
}

bool ArchiveLock::AcquireFile(const std::string& file, const std::string& shown, std::string& error) {
  struct stat before {};
  if (::stat(file.c_str(), &before) != 0) {
    error = "archive '" + shown + "' does not exist";
    return false;
  }
  if (!S_ISREG(before.st_mode)) {  // never open a FIFO or a device: it may block or have side effects
    error = "archive '" + shown + "' is not a regular file";
    return false;
  }
  const int fd = ::open(file.c_str(), O_RDWR | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    error = "archive '" + shown + "' cannot be opened for writing (" + std::strerror(errno) + ")";
    return false;
  }
  struct stat opened {};
  if (::fstat(fd, &opened) != 0 || !S_ISREG(opened.st_mode) || opened.st_dev != before.st_dev ||
      opened.st_ino != before.st_ino) {
    error = "archive '" + shown + "' changed while it was being opened";
    ::close(fd);
    return false;
  }
  struct flock lk {};
  lk.l_type = F_WRLCK;
  lk.l_whence = SEEK_SET;
  lk.l_start = static_cast<off_t>(kArchiveLockOffset);
  lk.l_len = 1;
  if (::fcntl(fd, F_OFD_SETLK, &lk) != 0) {
    error = (errno == EAGAIN || errno == EACCES) ? InUse(shown)
                                                 : "cannot lock archive '" + shown + "' (" + std::strerror(errno) + ")";
    ::close(fd);
    return false;
  }
  if (file_fd_ >= 0) ::close(file_fd_);
  file_fd_ = fd;
  return true;
}

ArchiveLock::~ArchiveLock() {
  if (file_fd_ >= 0) ::close(file_fd_);
  if (create_fd_ >= 0) ::close(create_fd_);
}

}  // namespace vibrobed::campaign
