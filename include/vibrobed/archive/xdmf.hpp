// An XDMF (v2) description of the snapshot datasets of a case, so ParaView
// opens the positions and velocities stored in the HDF5 archive directly.
#pragma once

#include <string>

#include "vibrobed/archive/archive.hpp"
#include "vibrobed/core/case_result.hpp"

namespace vibrobed::archive {

// Writes ARCHIVE with the extension replaced by .xdmf, for case 0; returns its path.
std::string WriteXdmf(const std::string& archive_path, const Layout& layout, const CaseResult& result);

}  // namespace vibrobed::archive
