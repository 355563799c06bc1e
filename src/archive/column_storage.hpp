// How a column of the schema table (schema.hpp) is stored as an HDF5 dataset:
// its type, its dimensions under a layout, and whether it exists (snapshot
// columns only with frames) and can grow (/attempts and /runs).
#pragma once

#include <hdf5.h>

#include <cstddef>
#include <limits>
#include <vector>

#include "h5.hpp"
#include "schema.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {

// Rows per chunk of the extensible datasets.
inline constexpr hsize_t kExtensibleChunk = 256;
// Fill value of f64 datasets, and of the unwritten tail of a row.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

hid_t NativeType(ColumnType type);        // -1 for the string types
std::size_t StringSize(ColumnType type);  // 0 for the numeric types
H5Handle TypeOf(ColumnType type);
std::vector<hsize_t> DimsOf(ColumnShape shape, const Layout& l);
bool IsSnapshot(ColumnShape shape);
bool IsExtensible(ColumnShape shape);
// Whether the archive of this layout has the column: snapshots only with frames,
// /adaptive only in adaptive campaigns, nothing newer than the file's version.
bool IsPresent(const Column& column, const Layout& l);

}  // namespace vibrobed::archive
