// Row checksums (cases/row_checksum): a 64-bit FNV-1a over the bytes of one
// case's row in every per-case dataset, in the schema's column order, written
// with the row just before its status commits it. HDF5 keeps no checksum of
// contiguous raw data, so this is what finds a flipped byte in a result.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "archive_handles.hpp"
#include "column_storage.hpp"
#include "h5_util.hpp"
#include "schema.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {

namespace {

constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
constexpr std::uint64_t kFnvPrime = 1099511628211ull;
constexpr std::int64_t kBlockRows = 64;  // rows hashed per read when verifying (bounds the memory)

void Feed(std::uint64_t& h, const unsigned char* bytes, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) h = (h ^ bytes[k]) * kFnvPrime;
}

bool IsCaseRow(ColumnShape s) {
  switch (s) {
    case ColumnShape::kCases:
    case ColumnShape::kCaseAxes:
    case ColumnShape::kCasePeriods:
    case ColumnShape::kCaseWindow:
    case ColumnShape::kCaseFlow:
    case ColumnShape::kCaseOverlap:
    case ColumnShape::kCasePhases:
    case ColumnShape::kCaseFrames:
    case ColumnShape::kCaseFrameParticles:
      return true;
    default:
      return false;
  }
}

// Memory type of a column's elements as hashed (the file's bytes, natively).
H5Handle MemType(const Column& c) { return TypeOf(c.type); }

}  // namespace

std::vector<std::string> RowChecksumColumns(const Layout& layout) {
  std::vector<std::string> names;
  for (const Column& c : Columns()) {
    if (IsCaseRow(c.shape) && IsPresent(c, layout) && std::string(c.name) != kRowChecksumColumn) {
      names.emplace_back(c.name);
    }
  }
  return names;
}

std::vector<std::uint64_t> Archive::RowChecksums(std::int64_t first, std::int64_t count, const RowCommit* commit) const {
  std::vector<std::uint64_t> h(static_cast<std::size_t>(count), kFnvOffset);
  for (std::int64_t r = 0; r < count; ++r) {
    const std::int64_t row = first + r;  // the row's own index: a row copied onto another does not match
    Feed(h[static_cast<std::size_t>(r)], reinterpret_cast<const unsigned char*>(&row), sizeof row);
  }
  std::vector<unsigned char> buffer;
  for (const Column& c : Columns()) {
    if (!IsCaseRow(c.shape) || !IsPresent(c, layout_) || std::string(c.name) == kRowChecksumColumn) continue;
    H5Handle mem_type = MemType(c);
    const std::size_t element = H5Tget_size(mem_type.get());
    if (commit && std::string(c.name) == "cases/status") {  // the status about to be committed
      const std::int32_t s = static_cast<std::int32_t>(commit->status);
      Feed(h[0], reinterpret_cast<const unsigned char*>(&s), sizeof s);
      continue;
    }
    if (commit && std::string(c.name) == "cases/reason") {
      const std::string text = FixedString(commit->reason, kReasonLength);
      Feed(h[0], reinterpret_cast<const unsigned char*>(text.data()), text.size());
      continue;
    }
    const hid_t ds = h5_->Dataset(c.name);
    H5Handle file_space{Check(H5Dget_space(ds), "H5Dget_space"), H5Sclose};
    const int rank = H5Sget_simple_extent_ndims(file_space.get());
    if (rank < 1 || rank > 3) throw ArchiveError(std::string("dataset '") + c.name + "' has an unexpected rank");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(file_space.get(), dims.data(), nullptr);
    if (static_cast<hsize_t>(first) + static_cast<hsize_t>(count) > dims[0]) throw ArchiveError(std::string("row out of range in ") + c.name);
    hsize_t per_row = 1;
    for (std::size_t k = 1; k < dims.size(); ++k) per_row *= dims[k];
    if (per_row == 0) continue;
    std::vector<hsize_t> start(dims.size(), 0), block(dims);
    start[0] = static_cast<hsize_t>(first);
    block[0] = static_cast<hsize_t>(count);
    CheckStatus(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, block.data(), nullptr),
                "select hyperslab");
    const hsize_t mem_dims[1] = {per_row * static_cast<hsize_t>(count)};
    H5Handle mem_space = Space(1, mem_dims);
    buffer.resize(static_cast<std::size_t>(mem_dims[0]) * element);
    CheckStatus(H5Dread(ds, mem_type.get(), mem_space.get(), file_space.get(), h5_->dxpl.get(), buffer.data()),
                std::string("read ") + c.name);
    const std::size_t row_bytes = static_cast<std::size_t>(per_row) * element;
    for (std::int64_t r = 0; r < count; ++r) {
      Feed(h[static_cast<std::size_t>(r)], buffer.data() + static_cast<std::size_t>(r) * row_bytes, row_bytes);
    }
  }
  return h;
}

void Archive::WriteRowChecksum(std::int64_t case_id, const RowCommit& commit) {
  if (!h5_->datasets.contains(kRowChecksumColumn)) return;  // a schema-1 file
  const std::uint64_t sum = RowChecksums(case_id, 1, &commit)[0];
  WriteRowSlab(h5_->Dataset(kRowChecksumColumn), H5T_NATIVE_UINT64, h5_->dxpl.get(), case_id, &sum, 1,
               kRowChecksumColumn);
}

void Archive::ClearRowChecksum(std::int64_t case_id) {
  if (!h5_->datasets.contains(kRowChecksumColumn)) return;
  const std::uint64_t none = 0;
  WriteRowSlab(h5_->Dataset(kRowChecksumColumn), H5T_NATIVE_UINT64, h5_->dxpl.get(), case_id, &none, 1,
               kRowChecksumColumn);
}

bool Archive::HasRowChecksums() const { return h5_->datasets.contains(kRowChecksumColumn); }

std::vector<std::int64_t> Archive::CorruptRows() const {
  std::vector<std::int64_t> bad;
  if (!HasRowChecksums()) return bad;
  const std::vector<int> status = ReadStatus();
  const std::vector<std::uint64_t> stored =
      ReadAll<std::uint64_t>(h5_->Dataset(kRowChecksumColumn), H5T_NATIVE_UINT64, h5_->dxpl.get());
  const auto n = static_cast<std::int64_t>(std::min(status.size(), stored.size()));
  for (std::int64_t first = 0; first < n; first += kBlockRows) {
    const std::int64_t count = std::min(kBlockRows, n - first);
    const std::vector<std::uint64_t> sums = RowChecksums(first, count, nullptr);
    for (std::int64_t r = 0; r < count; ++r) {
      const auto c = static_cast<std::size_t>(first + r);
      // A committed row carries the checksum of its contents; any other row none
      // (0: WriteRunning and WriteStatus clear it), so a status damaged from
      // done or failed to another value is found too.
      const bool committed =
          status[c] == static_cast<int>(CaseStatus::kDone) || status[c] == static_cast<int>(CaseStatus::kFailed);
      if (committed ? sums[static_cast<std::size_t>(r)] != stored[c] : stored[c] != 0) bad.push_back(first + r);
    }
  }
  return bad;
}

}  // namespace vibrobed::archive
