// A stop signal (SIGTERM, SIGUSR1, SIGINT) that arrives while a sweep creates its
// archive: creation is finished (the handler only notes the signal), the file
// gets its name, and the sweep stops before any case, with exit code 75. Nothing
// is left as ARCHIVE.partial; resume runs the campaign.
#pragma once

#include <boost/mpi/collectives.hpp>
#include <boost/mpi/communicator.hpp>
#include <cstdio>
#include <string>

#include "signals.hpp"

namespace vibrobed::campaign {

// Collective: rank 0's view decides (every rank learns it).
inline bool StoppedDuringCreation(const boost::mpi::communicator& comm, const std::string& path) {
  int signal = comm.rank() == 0 && StopSignalled() ? StopSignalNumber() : 0;
  boost::mpi::broadcast(comm, signal, 0);
  if (signal == 0) return false;
  if (comm.rank() == 0) {
    std::fprintf(stderr,
                 "vibrobed: stop signal %d while the archive was created: no case was run; continue with: vibrobed "
                 "resume %s (exit code 75)\n",
                 signal, path.c_str());
  }
  return true;
}

}  // namespace vibrobed::campaign
