// What built this binary and what it runs on, for archive provenance.
#pragma once

#include <string>

namespace vibrobed::campaign {

struct BuildInfo {
  std::string git_commit;
  bool git_dirty = false;
  std::string compiler;
  std::string mpi_version;  // empty unless MPI is initialised
  std::string hdf5_version;
};

BuildInfo CurrentBuildInfo(bool with_mpi);
std::string HostName();
double UnixTime();

}  // namespace vibrobed::campaign
