// Error handling across ranks: one verdict for all, or the whole job aborted
// when one rank alone fails where the others would wait for it forever.
#pragma once

#include <boost/mpi/collectives.hpp>
#include <boost/mpi/communicator.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "vibrobed/campaign/runner.hpp"

namespace vibrobed::campaign {

// Collective: rank 0 decides, everyone learns the verdict.
inline bool AgreeOk(const boost::mpi::communicator& comm, std::string& error) {
  boost::mpi::broadcast(comm, error, 0);
  if (!error.empty()) {
    if (comm.rank() == 0) std::fprintf(stderr, "vibrobed: %s\n", error.c_str());
    return false;
  }
  return true;
}

// Runs `body`, a part where an error may strike one rank alone (its own writes,
// rank 0's bookkeeping, a collective step that fails on one rank only, e.g. on a
// full disk). The other ranks would wait for that rank forever, and so would it,
// in the archive's collective close: with more than one rank the job is aborted
// here (exit 1), before anything is unwound; the archive then stands as after a
// kill and resume continues it. A single rank rethrows.
template <typename F>
auto OrAbort(const boost::mpi::communicator& comm, F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const std::exception& e) {
    if (comm.size() == 1) throw;
    std::fprintf(stderr, "vibrobed: rank %d: %s; aborting the job (the archive keeps its committed cases)\n",
                 comm.rank(), e.what());
    std::fflush(stderr);
    comm.abort(kExitInternal);
    throw;  // not reached
  }
}

}  // namespace vibrobed::campaign
