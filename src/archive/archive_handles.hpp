// The HDF5 state of an open Archive, kept out of the public header.
#pragma once

#include <hdf5.h>

#include <map>
#include <string>

#include "h5.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive::detail {

struct ArchiveHandles {
  ArchiveHandles() = default;
  ArchiveHandles(const ArchiveHandles&) = delete;
  ArchiveHandles& operator=(const ArchiveHandles&) = delete;
  ~ArchiveHandles() { Close(); }

  // The open dataset `name` (ArchiveError if the archive has none).
  hid_t Dataset(const std::string& name) const;
  // The datasets first, then the transfer list, then the file.
  void Close();

  H5Handle file;
  H5Handle dxpl;  // independent MPI-IO transfers when parallel
  std::map<std::string, H5Handle> datasets;
};

}  // namespace vibrobed::archive::detail
