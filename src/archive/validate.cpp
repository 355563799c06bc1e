#include "validate.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "column_storage.hpp"
#include "h5.hpp"
#include "schema.hpp"

namespace vibrobed::archive {

// Checks what resume, rerun and status rely on before they trust an existing
// file: every dataset has the layout's shape and its data lies inside the file,
// and the values used as indices are in range. A corrupt file then fails with
// an ArchiveError up front instead of crashing or failing half-way through a run.
void ValidateContents(const std::string& path, const Layout& l, hid_t file) {
  QuietErrors quiet;
  auto corrupt = [&](const std::string& what) { return ArchiveError("'" + path + "' is corrupt: " + what); };
  hsize_t file_size = 0;
  if (H5Fget_filesize(file, &file_size) < 0) throw corrupt("cannot get the file size");
  auto open = [&](const char* name) {
    H5Handle ds{H5Dopen2(file, name, H5P_DEFAULT), H5Dclose};
    if (!ds) throw corrupt(std::string("cannot open dataset '") + name + "'");
    return ds;
  };
  for (const Column& c : Columns()) {
    if (!IsPresent(c, l)) continue;
    H5Handle ds = open(c.name);
    H5Handle space{H5Dget_space(ds.get()), H5Sclose};
    const int rank = space ? H5Sget_simple_extent_ndims(space.get()) : -1;
    if (rank < 0) throw corrupt(std::string("dataset '") + c.name + "' has no readable shape");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    if (IsExtensible(c.shape) ? rank != 1 : dims != DimsOf(c.shape, l)) {
      throw corrupt(std::string("dataset '") + c.name + "' does not have the shape of the archive's layout");
    }
    {
      // The element type too: a string column read as numbers (or the reverse)
      // would be converted or overflow the buffer sized for the schema's type.
      H5Handle type{H5Dget_type(ds.get()), H5Tclose};
      const H5T_class_t cls = type ? H5Tget_class(type.get()) : H5T_NO_CLASS;
      const std::size_t size = type ? H5Tget_size(type.get()) : 0;
      const std::size_t string_size = StringSize(c.type);
      const bool ok = string_size ? cls == H5T_STRING && H5Tis_variable_str(type.get()) <= 0 && size == string_size
                      : c.type == ColumnType::kF64 ? cls == H5T_FLOAT && size == 8
                      : c.type == ColumnType::kI32 ? cls == H5T_INTEGER && size == 4
                                                   : cls == H5T_INTEGER && size == 8;
      if (!ok) throw corrupt(std::string("dataset '") + c.name + "' does not have the type of the schema");
    }
    if (IsExtensible(c.shape)) {
      // Allocated early: exactly one chunk per 256 rows, each found under its own
      // offset. (A chunk the index cannot find would be allocated anew by the one
      // rank writing to it, and parallel HDF5 hangs when ranks' metadata differ.)
      hsize_t chunks = 0;
      const hsize_t expected = (dims[0] + kExtensibleChunk - 1) / kExtensibleChunk;
      if (H5Dget_num_chunks(ds.get(), space.get(), &chunks) < 0 || chunks != expected) {
        throw corrupt(std::string("the chunk index of dataset '") + c.name + "' is damaged");
      }
      std::vector<bool> seen(static_cast<std::size_t>(expected), false);
      for (hsize_t k = 0; k < chunks; ++k) {
        unsigned mask = 0;
        haddr_t addr = HADDR_UNDEF;
        hsize_t size = 0, offset[1] = {0};
        if (H5Dget_chunk_info(ds.get(), space.get(), k, offset, &mask, &addr, &size) < 0 || addr == HADDR_UNDEF ||
            addr > file_size || size > file_size - addr || offset[0] % kExtensibleChunk != 0 ||
            offset[0] / kExtensibleChunk >= expected || seen[static_cast<std::size_t>(offset[0] / kExtensibleChunk)]) {
          throw corrupt(std::string("the chunk index of dataset '") + c.name + "' is damaged");
        }
        seen[static_cast<std::size_t>(offset[0] / kExtensibleChunk)] = true;
      }
    } else {
      const haddr_t addr = H5Dget_offset(ds.get());
      const hsize_t size = H5Dget_storage_size(ds.get());
      H5Handle type{H5Dget_type(ds.get()), H5Tclose};
      hsize_t needed = type ? H5Tget_size(type.get()) : 0;
      for (hsize_t d : dims) needed *= d;
      if (addr == HADDR_UNDEF || needed == 0 || size < needed || addr > file_size || size > file_size - addr) {
        throw corrupt(std::string("the data of dataset '") + c.name + "' lies outside the file");
      }
    }
  }
  auto read = [&](const char* name, hid_t mem_type, auto& values) {
    H5Handle ds = open(name);
    H5Handle space{H5Dget_space(ds.get()), H5Sclose};
    values.resize(
        static_cast<std::size_t>(std::max<hssize_t>(0, space ? H5Sget_simple_extent_npoints(space.get()) : 0)));
    if (!values.empty() && H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
      throw corrupt(std::string("cannot read dataset '") + name + "'");
    }
  };
  std::vector<std::int32_t> status, outcome;
  std::vector<std::int64_t> case_id, grid_index, attempt_case;
  read("cases/status", H5T_NATIVE_INT32, status);
  read("cases/case_id", H5T_NATIVE_INT64, case_id);
  read("cases/grid_index", H5T_NATIVE_INT64, grid_index);
  read("attempts/case_id", H5T_NATIVE_INT64, attempt_case);
  read("attempts/outcome", H5T_NATIVE_INT32, outcome);
  for (std::size_t c = 0; c < status.size(); ++c) {
    if (status[c] < 0 || status[c] > static_cast<int>(CaseStatus::kReserved)) throw corrupt("cases/status[" + std::to_string(c) + "] is not a status");
    if (case_id[c] != static_cast<std::int64_t>(c)) throw corrupt("cases/case_id[" + std::to_string(c) + "] is wrong");
    if (grid_index[c] < 0 || grid_index[c] >= l.grid_points) {
      throw corrupt("cases/grid_index[" + std::to_string(c) + "] is out of range");
    }
  }
  // (Lengths may differ for a moment while a running sweep extends the table.)
  for (std::size_t k = 0; k < std::min(attempt_case.size(), outcome.size()); ++k) {
    if (attempt_case[k] < -1 || attempt_case[k] >= l.cases) {
      throw corrupt("attempts/case_id[" + std::to_string(k) + "] is out of range");
    }
    if (attempt_case[k] >= 0 && (outcome[k] < 0 || outcome[k] > 4)) {
      throw corrupt("attempts/outcome[" + std::to_string(k) + "] is not an outcome");
    }
  }
}

}  // namespace vibrobed::archive
