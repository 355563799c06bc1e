// The checks an existing archive passes before resume, rerun or status trust it.
#pragma once

#include <hdf5.h>

#include <string>

#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {

// Throws ArchiveError("'<path>' is corrupt: ...") naming the first problem.
void ValidateContents(const std::string& path, const Layout& l, hid_t file);

}  // namespace vibrobed::archive
