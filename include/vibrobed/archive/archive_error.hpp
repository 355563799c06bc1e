// What the archive throws for a missing, foreign, corrupt or unwritable file
// and for a failing HDF5 call (the message names the file or the operation).
#pragma once

#include <stdexcept>

namespace vibrobed::archive {

class ArchiveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vibrobed::archive
