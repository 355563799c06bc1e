// Copying an archive's rows into a larger one (vibrobed extend): every case row,
// attempt and run of the old file lands at the same index of the new file,
// whose datasets are at least as large in every dimension. Aggregates and the
// plan are not copied: the new file has its own plan, and aggregates are
// recomputed when the extended campaign finishes.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "archive_handles.hpp"
#include "column_storage.hpp"
#include "h5_util.hpp"
#include "schema.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {
namespace {

bool Copied(ColumnShape shape) {
  return shape != ColumnShape::kGrid && shape != ColumnShape::kGridAxes && shape != ColumnShape::kAdaptive;
}

}  // namespace

void Archive::GrowExtensible(std::int64_t attempt_rows, std::int64_t run_rows) {
  for (const Column& c : Columns()) {
    if (!IsPresent(c, layout_) || !IsExtensible(c.shape)) continue;
    const hid_t ds = h5_->Dataset(c.name);
    const std::int64_t want = c.shape == ColumnShape::kAttempts ? attempt_rows : run_rows;
    if (Rows(ds) < want) {
      const hsize_t rows[1] = {static_cast<hsize_t>(want)};
      CheckStatus(H5Dset_extent(ds, rows), std::string("extend ") + c.name);
    }
  }
  Flush();
}

void Archive::CopyRowsFrom(const std::string& old_path) {
  H5Handle old{H5Fopen(old_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (!old) throw ArchiveError("cannot open '" + old_path + "' to copy its rows");
  for (const Column& c : Columns()) {
    if (!IsPresent(c, layout_) || !Copied(c.shape)) continue;
    H5Handle from;
    {
      QuietErrors quiet;
      if (H5Lexists(old.get(), c.name, H5P_DEFAULT) <= 0) continue;  // e.g. snapshots the old file had none of
      from = H5Handle{H5Dopen2(old.get(), c.name, H5P_DEFAULT), H5Dclose};
    }
    if (!from) throw ArchiveError("'" + old_path + "': cannot open dataset '" + c.name + "'");
    H5Handle type{Check(H5Dget_type(from.get()), "H5Dget_type"), H5Tclose};
    H5Handle space{Check(H5Dget_space(from.get()), "H5Dget_space"), H5Sclose};
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    const hid_t to = h5_->Dataset(c.name);
    H5Handle to_space{Check(H5Dget_space(to), "H5Dget_space"), H5Sclose};
    std::vector<hsize_t> to_dims(dims.size());
    if (H5Sget_simple_extent_ndims(to_space.get()) != rank) {
      throw ArchiveError("dataset '" + std::string(c.name) + "' changed rank: cannot copy it");
    }
    H5Sget_simple_extent_dims(to_space.get(), to_dims.data(), nullptr);
    hsize_t elements = 1;
    for (std::size_t d = 0; d < dims.size(); ++d) {
      if (dims[d] > to_dims[d]) throw ArchiveError("dataset '" + std::string(c.name) + "' shrank: cannot copy it");
      elements *= dims[d];
    }
    if (elements == 0) continue;
    std::vector<unsigned char> buffer(static_cast<std::size_t>(elements) * H5Tget_size(type.get()));
    CheckStatus(H5Dread(from.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()),
                std::string("read ") + c.name);
    const std::vector<hsize_t> start(dims.size(), 0);
    CheckStatus(H5Sselect_hyperslab(to_space.get(), H5S_SELECT_SET, start.data(), nullptr, dims.data(), nullptr),
                "H5Sselect_hyperslab");
    H5Handle memory{Check(H5Screate_simple(rank, dims.data(), nullptr), "H5Screate_simple"), H5Sclose};
    CheckStatus(H5Dwrite(to, type.get(), memory.get(), to_space.get(), h5_->dxpl.get(), buffer.data()),
                std::string("write ") + c.name);
  }
  bool old_has_checksums = false;
  {
    QuietErrors quiet;
    old_has_checksums = H5Lexists(old.get(), kRowChecksumColumn, H5P_DEFAULT) > 0;
  }
  // The committed rows of an archive older than the checksums (schema 2) get
  // theirs as copied: otherwise every one of them would be reported as not matching.
  if (old_has_checksums || !HasRowChecksums()) return;
  const std::vector<int> status = ReadStatus();
  const auto n = static_cast<std::int64_t>(status.size());
  constexpr std::int64_t kBlock = 64;
  for (std::int64_t first = 0; first < n; first += kBlock) {
    const std::int64_t count = std::min(kBlock, n - first);
    const std::vector<std::uint64_t> sums = RowChecksums(first, count, nullptr);
    for (std::int64_t r = 0; r < count; ++r) {
      const int s = status[static_cast<std::size_t>(first + r)];
      if (s != static_cast<int>(CaseStatus::kDone) && s != static_cast<int>(CaseStatus::kFailed)) continue;
      WriteRowSlab(h5_->Dataset(kRowChecksumColumn), H5T_NATIVE_UINT64, h5_->dxpl.get(), first + r,
                   &sums[static_cast<std::size_t>(r)], 1, kRowChecksumColumn);
    }
  }
}

}  // namespace vibrobed::archive
