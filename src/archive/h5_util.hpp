// Small HDF5 helpers of the archive: scalar attributes, fixed-length strings,
// one-row writes and whole-dataset reads. Every failure throws ArchiveError.
#pragma once

#include <hdf5.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "h5.hpp"

namespace vibrobed::archive {

// Longest string attribute read back (the campaign name, the axis keys): larger
// ones are refused as damaged rather than allocated.
inline constexpr std::size_t kMaxStringAttribute = std::size_t{64} << 20;

void WriteStringAttribute(hid_t object, const char* name, const std::string& value);
void WriteIntAttribute(hid_t object, const char* name, std::int64_t value);
std::string ReadStringAttribute(hid_t object, const char* name);
std::int64_t ReadIntAttribute(hid_t object, const char* name);

// The axis keys are stored as one attribute, one key per line.
std::string JoinLines(const std::vector<std::string>& items);
std::vector<std::string> SplitLines(const std::string& s);

// `s` in a NUL-padded buffer of `size` bytes (cut to size - 1 bytes).
std::string FixedString(const std::string& s, std::size_t size);

// Writes `count` elements of a row slab starting at [row, 0, ...] of a dataset.
void WriteRowSlab(hid_t ds, hid_t mem_type, hid_t dxpl, std::int64_t row, const void* data, std::size_t count,
                  const char* name);

// Length of the first dimension.
std::int64_t Rows(hid_t ds);

template <typename T>
std::vector<T> ReadAll(hid_t ds, hid_t type, hid_t dxpl) {
  H5Handle space{Check(H5Dget_space(ds), "H5Dget_space"), H5Sclose};
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<T> values(static_cast<std::size_t>(std::max<hssize_t>(0, n)));
  if (!values.empty()) CheckStatus(H5Dread(ds, type, H5S_ALL, H5S_ALL, dxpl, values.data()), "read");
  return values;
}

// Every element of a fixed-length string dataset, cut at its NUL.
std::vector<std::string> ReadStrings(hid_t ds, std::size_t size, hid_t dxpl);

}  // namespace vibrobed::archive
