#include "vibrobed/campaign/output_path.hpp"

#include <sys/stat.h>

#include <filesystem>

namespace vibrobed::campaign {
namespace fs = std::filesystem;

std::string CheckOutputPath(const std::string& path) {
  if (path.empty()) return "--out '': the output path is empty";
  if (path.find('\0') != std::string::npos) return "--out: the output path contains a NUL byte";
  const fs::path p(path);
  const std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..") return "--out '" + path + "': the output path names a directory";
  if (name.size() > kMaxArchiveNameLength) {
    return "--out: the archive's file name is " + std::to_string(name.size()) + " bytes long; the limit is " +
           std::to_string(kMaxArchiveNameLength) + " (Open MPI names its lock files after it)";
  }
  if (path.size() > kMaxArchivePathLength) {
    return "--out: the archive's path is " + std::to_string(path.size()) + " bytes long; the limit is " +
           std::to_string(kMaxArchivePathLength) +
           " (Open MPI's shared-file locking overflows a buffer beyond it): use a shorter or relative path";
  }
  struct stat st {};
  const std::string partial = path + ".partial";
  if (::lstat(partial.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    return "'" + partial + "' exists and is not a regular file (a directory, link or device): remove it";
  }
  return "";
}

}  // namespace vibrobed::campaign
