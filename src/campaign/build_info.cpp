#include "vibrobed/campaign/build_info.hpp"

#include <hdf5.h>
#include <mpi.h>
#include <unistd.h>

#include <chrono>

#include "git_revision.hpp"  // generated at build time (src/campaign/git_revision.cmake)

namespace vibrobed::campaign {

BuildInfo CurrentBuildInfo(bool with_mpi) {
  BuildInfo info;
  info.git_commit = VIBROBED_GIT_COMMIT;
  info.git_dirty = VIBROBED_GIT_DIRTY != 0;
  info.compiler = std::string("g++ ") + __VERSION__;
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  info.hdf5_version = std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
  if (with_mpi) {
    char version[MPI_MAX_LIBRARY_VERSION_STRING];
    int length = 0;
    MPI_Get_library_version(version, &length);
    info.mpi_version.assign(version, static_cast<std::size_t>(length));
    while (!info.mpi_version.empty() && (info.mpi_version.back() == '\n' || info.mpi_version.back() == '\0')) {
      info.mpi_version.pop_back();
    }
    if (const auto cut = info.mpi_version.find(','); cut != std::string::npos) info.mpi_version.resize(cut);
  }
  return info;
}

std::string HostName() {
  char name[256] = {0};
  gethostname(name, sizeof name - 1);
  return name;
}

double UnixTime() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

}  // namespace vibrobed::campaign
