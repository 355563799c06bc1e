#include "vibrobed/archive/archive.hpp"

#include <H5FDmpio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "schema.hpp"
#include "vibrobed/core/measure/statistics.hpp"

namespace vibrobed::archive {
namespace {

constexpr hsize_t kExtensibleChunk = 256;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

hid_t NativeType(ColumnType type) {
  switch (type) {
    case ColumnType::kF64:
      return H5T_NATIVE_DOUBLE;
    case ColumnType::kI64:
      return H5T_NATIVE_INT64;
    case ColumnType::kI32:
      return H5T_NATIVE_INT32;
    case ColumnType::kU64:
      return H5T_NATIVE_UINT64;
    default:
      return -1;
  }
}

std::size_t StringSize(ColumnType type) {
  switch (type) {
    case ColumnType::kReason:
      return kReasonLength;
    case ColumnType::kHost:
      return kHostLength;
    case ColumnType::kCommand:
      return kCommandLength;
    case ColumnType::kKind:
      return 16;
    default:
      return 0;
  }
}

std::vector<hsize_t> DimsOf(ColumnShape shape, const Layout& l) {
  const auto n = static_cast<hsize_t>(l.cases);
  const auto axes = static_cast<hsize_t>(std::max<std::size_t>(1, l.axis_keys.size()));
  switch (shape) {
    case ColumnShape::kCases:
      return {n};
    case ColumnShape::kCaseAxes:
      return {n, axes};
    case ColumnShape::kCasePeriods:
      return {n, static_cast<hsize_t>(l.max_periods)};
    case ColumnShape::kCaseWindow:
      return {n, static_cast<hsize_t>(l.max_window)};
    case ColumnShape::kCaseFlow:
      return {n, static_cast<hsize_t>(l.flow_nz), static_cast<hsize_t>(l.flow_nx)};
    case ColumnShape::kCaseOverlap:
      return {n, static_cast<hsize_t>(kPairClassCount)};
    case ColumnShape::kCasePhases:
      return {n, static_cast<hsize_t>(Phase::kCount)};
    case ColumnShape::kCaseFrames:
      return {n, static_cast<hsize_t>(l.snapshot_frames)};
    case ColumnShape::kCaseFrameParticles:
      return {n, static_cast<hsize_t>(l.snapshot_frames), static_cast<hsize_t>(l.sub_particles)};
    case ColumnShape::kGrid:
      return {static_cast<hsize_t>(l.grid_points)};
    case ColumnShape::kGridAxes:
      return {static_cast<hsize_t>(l.grid_points), axes};
    case ColumnShape::kAttempts:
      return {static_cast<hsize_t>(l.attempt_capacity)};
    case ColumnShape::kRuns:
      return {1};
  }
  return {n};
}

bool IsSnapshot(ColumnShape shape) {
  return shape == ColumnShape::kCaseFrames || shape == ColumnShape::kCaseFrameParticles;
}
bool IsExtensible(ColumnShape shape) { return shape == ColumnShape::kAttempts || shape == ColumnShape::kRuns; }

H5Handle TypeOf(ColumnType type) {
  if (const std::size_t size = StringSize(type)) return StringType(size);
  return {Check(H5Tcopy(NativeType(type)), "H5Tcopy"), H5Tclose};
}

void WriteStringAttribute(hid_t object, const char* name, const std::string& value) {
  H5Handle type = StringType(std::max<std::size_t>(1, value.size() + 1));
  H5Handle space{Check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose};
  H5Handle attr{Check(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      std::string("create attribute ") + name),
                H5Aclose};
  CheckStatus(H5Awrite(attr.get(), type.get(), value.c_str()), std::string("write attribute ") + name);
}

void WriteIntAttribute(hid_t object, const char* name, std::int64_t value) {
  H5Handle space{Check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose};
  H5Handle attr{Check(H5Acreate2(object, name, H5T_NATIVE_INT64, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      std::string("create attribute ") + name),
                H5Aclose};
  CheckStatus(H5Awrite(attr.get(), H5T_NATIVE_INT64, &value), std::string("write attribute ") + name);
}

std::string ReadStringAttribute(hid_t object, const char* name) {
  QuietErrors quiet;
  if (H5Aexists(object, name) <= 0) throw ArchiveError(std::string("missing attribute '") + name + "'");
  H5Handle attr{Check(H5Aopen(object, name, H5P_DEFAULT), std::string("open attribute ") + name), H5Aclose};
  H5Handle file_type{Check(H5Aget_type(attr.get()), "H5Aget_type"), H5Tclose};
  if (H5Tget_class(file_type.get()) != H5T_STRING || H5Tis_variable_str(file_type.get()) > 0) {
    throw ArchiveError(std::string("attribute '") + name + "' is not a fixed-length string");
  }
  const std::size_t size = H5Tget_size(file_type.get());
  H5Handle type = StringType(size);
  std::string value(size, '\0');
  CheckStatus(H5Aread(attr.get(), type.get(), value.data()), std::string("read attribute ") + name);
  value.resize(std::strlen(value.c_str()));
  return value;
}

std::int64_t ReadIntAttribute(hid_t object, const char* name) {
  QuietErrors quiet;
  if (H5Aexists(object, name) <= 0) throw ArchiveError(std::string("missing attribute '") + name + "'");
  H5Handle attr{Check(H5Aopen(object, name, H5P_DEFAULT), std::string("open attribute ") + name), H5Aclose};
  std::int64_t value = 0;
  CheckStatus(H5Aread(attr.get(), H5T_NATIVE_INT64, &value), std::string("read attribute ") + name);
  return value;
}

std::string JoinLines(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : "\n") + item;
  return s;
}

std::vector<std::string> SplitLines(const std::string& s) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start < s.size()) {
    const std::size_t end = s.find('\n', start);
    items.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return items;
}

void CreateFixedString(hid_t file, const char* name, const std::string& text, const char* description) {
  H5Handle type = StringType(std::max<std::size_t>(1, text.size() + 1));
  H5Handle space{Check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose};
  H5Handle dcpl = Plist(H5P_DATASET_CREATE);
  CheckStatus(H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY), "H5Pset_alloc_time");
  H5Handle ds{Check(H5Dcreate2(file, name, type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                    std::string("create ") + name),
              H5Dclose};
  // Like every dataset of the schema table, the provenance texts describe themselves.
  WriteStringAttribute(ds.get(), "units", "text");
  WriteStringAttribute(ds.get(), "description", description);
}

std::string FixedString(const std::string& s, std::size_t size) {
  std::string out(size, '\0');
  std::memcpy(out.data(), s.data(), std::min(s.size(), size - 1));
  return out;
}

double Now() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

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
    if (IsSnapshot(c.shape) && l.snapshot_frames == 0) continue;
    H5Handle ds = open(c.name);
    H5Handle space{H5Dget_space(ds.get()), H5Sclose};
    const int rank = space ? H5Sget_simple_extent_ndims(space.get()) : -1;
    if (rank < 0) throw corrupt(std::string("dataset '") + c.name + "' has no readable shape");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    if (IsExtensible(c.shape) ? rank != 1 : dims != DimsOf(c.shape, l)) {
      throw corrupt(std::string("dataset '") + c.name + "' does not have the shape of the archive's layout");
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
    if (status[c] < 0 || status[c] > 3) throw corrupt("cases/status[" + std::to_string(c) + "] is not a status");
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

}  // namespace

Archive::Archive(Archive&&) noexcept = default;
Archive& Archive::operator=(Archive&&) noexcept = default;
Archive::~Archive() {
  datasets_.clear();
  dxpl_.Reset();
  file_.Reset();
}

Archive Archive::Create(const std::string& path, MPI_Comm comm, const Layout& layout, const Provenance& provenance,
                        const std::vector<CasePlan>& plans, const std::vector<std::vector<double>>& grid_params) {
  Archive a;
  a.path_ = path;
  a.layout_ = layout;
  a.parallel_ = true;
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  H5Handle fapl = Plist(H5P_FILE_ACCESS);
  CheckStatus(H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), "H5Pset_fapl_mpio");
  {
    QuietErrors quiet;
    a.file_ = H5Handle{H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl.get()), H5Fclose};
  }
  if (!a.file_) throw ArchiveError("cannot create archive '" + path + "' (exists or directory not writable)");
  const hid_t file = a.file_.get();
  for (const char* group : {"cases", "grid", "aggregates", "attempts", "runs", "provenance"}) {
    H5Handle g{
        Check(H5Gcreate2(file, group, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), std::string("create group ") + group),
        H5Gclose};
  }
  WriteStringAttribute(file, "format", kFormatName);
  WriteIntAttribute(file, "schema_version", kSchemaVersion);
  WriteStringAttribute(file, "campaign_name", provenance.campaign_name);
  WriteIntAttribute(file, "cases", layout.cases);
  WriteIntAttribute(file, "grid_points", layout.grid_points);
  WriteIntAttribute(file, "replicas", layout.replicas);
  WriteIntAttribute(file, "max_periods", layout.max_periods);
  WriteIntAttribute(file, "max_window", layout.max_window);
  WriteIntAttribute(file, "flow_nx", layout.flow_nx);
  WriteIntAttribute(file, "flow_nz", layout.flow_nz);
  WriteIntAttribute(file, "snapshot_frames", layout.snapshot_frames);
  WriteIntAttribute(file, "sub_particles", layout.sub_particles);
  WriteStringAttribute(file, "axes", JoinLines(layout.axis_keys));
  WriteStringAttribute(file, "campaign_seed", std::to_string(provenance.campaign_seed));

  for (const Column& c : Columns()) {
    if (IsSnapshot(c.shape) && layout.snapshot_frames == 0) continue;
    const std::vector<hsize_t> dims = DimsOf(c.shape, layout);
    H5Handle dcpl = Plist(H5P_DATASET_CREATE);
    H5Handle space;
    if (IsExtensible(c.shape)) {
      const hsize_t max[1] = {H5S_UNLIMITED};
      const hsize_t chunk[1] = {kExtensibleChunk};
      CheckStatus(H5Pset_chunk(dcpl.get(), 1, chunk), "H5Pset_chunk");
      space = Space(1, dims.data(), max);
    } else {
      CheckStatus(H5Pset_layout(dcpl.get(), H5D_CONTIGUOUS), "H5Pset_layout");
      space = Space(static_cast<int>(dims.size()), dims.data());
    }
    CheckStatus(H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY), "H5Pset_alloc_time");
    CheckStatus(H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_ALLOC), "H5Pset_fill_time");
    H5Handle type = TypeOf(c.type);
    const std::int64_t fill_i64 = std::string(c.name) == "cases/status" ? 0 : -1;
    const std::int32_t fill_i32 = static_cast<std::int32_t>(fill_i64);
    const std::uint64_t fill_u64 = 0;
    const double fill_f64 = kNaN;
    const void* fill = nullptr;
    switch (c.type) {
      case ColumnType::kF64:
        fill = &fill_f64;
        break;
      case ColumnType::kI64:
        fill = &fill_i64;
        break;
      case ColumnType::kI32:
        fill = &fill_i32;
        break;
      case ColumnType::kU64:
        fill = &fill_u64;
        break;
      default:
        break;
    }
    if (fill) CheckStatus(H5Pset_fill_value(dcpl.get(), type.get(), fill), "H5Pset_fill_value");
    H5Handle ds{Check(H5Dcreate2(file, c.name, type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                      std::string("create dataset ") + c.name),
                H5Dclose};
    WriteStringAttribute(ds.get(), "units", c.units);
    WriteStringAttribute(ds.get(), "description", c.description);
  }
  CreateFixedString(file, "provenance/campaign_text", provenance.campaign_text,
                    "the campaign file as it was read (resume and rerun plan from it)");
  CreateFixedString(file, "provenance/scene_text", provenance.scene_text,
                    "the campaign's base scene file as it was read");
  {
    H5Handle g{Check(H5Gopen2(file, "provenance", H5P_DEFAULT), "open provenance"), H5Gclose};
    WriteStringAttribute(g.get(), "git_commit", provenance.git_commit);
    WriteIntAttribute(g.get(), "git_dirty", provenance.git_dirty ? 1 : 0);
    WriteStringAttribute(g.get(), "compiler", provenance.compiler);
    WriteStringAttribute(g.get(), "mpi_version", provenance.mpi_version);
    WriteStringAttribute(g.get(), "hdf5_version", provenance.hdf5_version);
    WriteStringAttribute(g.get(), "created", std::to_string(Now()));
  }
  a.OpenAllDatasets();

  // Rank 0 alone writes the plan. If that fails, unwinding would close the file,
  // a collective step the other ranks never join: with more ranks, abort the job.
  if (rank == 0) try {
      const auto n = static_cast<std::size_t>(layout.cases);
      std::vector<std::int64_t> ids(n), grid(n);
      std::vector<std::int32_t> replica(n);
      std::vector<std::uint64_t> seeds(n);
      std::vector<double> gamma(n), omega(n), dc(n);
      const std::size_t axes = std::max<std::size_t>(1, layout.axis_keys.size());
      std::vector<double> params(n * axes, kNaN);
      for (std::size_t c = 0; c < n; ++c) {
        ids[c] = static_cast<std::int64_t>(c);
        grid[c] = plans[c].grid_index;
        replica[c] = plans[c].replica;
        seeds[c] = plans[c].seed;
        gamma[c] = plans[c].gamma;
        omega[c] = plans[c].omega;
        dc[c] = plans[c].dc;
        for (std::size_t k = 0; k < plans[c].params.size(); ++k) params[c * axes + k] = plans[c].params[k];
      }
      auto write_all = [&](const char* name, hid_t type, const void* data) {
        CheckStatus(H5Dwrite(a.Dataset(name), type, H5S_ALL, H5S_ALL, a.dxpl_.get(), data),
                    std::string("write ") + name);
      };
      write_all("cases/case_id", H5T_NATIVE_INT64, ids.data());
      write_all("cases/grid_index", H5T_NATIVE_INT64, grid.data());
      write_all("cases/replica", H5T_NATIVE_INT32, replica.data());
      write_all("cases/seed", H5T_NATIVE_UINT64, seeds.data());
      write_all("cases/gamma", H5T_NATIVE_DOUBLE, gamma.data());
      write_all("cases/omega", H5T_NATIVE_DOUBLE, omega.data());
      write_all("cases/dc", H5T_NATIVE_DOUBLE, dc.data());
      write_all("cases/params", H5T_NATIVE_DOUBLE, params.data());
      std::vector<double> gp(static_cast<std::size_t>(layout.grid_points) * axes, kNaN);
      for (std::size_t g = 0; g < grid_params.size(); ++g) {
        for (std::size_t k = 0; k < grid_params[g].size(); ++k) gp[g * axes + k] = grid_params[g][k];
      }
      write_all("grid/params", H5T_NATIVE_DOUBLE, gp.data());
      for (const auto& [name, text] : {std::pair{"provenance/campaign_text", &provenance.campaign_text},
                                       std::pair{"provenance/scene_text", &provenance.scene_text}}) {
        H5Handle ds{Check(H5Dopen2(file, name, H5P_DEFAULT), name), H5Dclose};
        H5Handle type{Check(H5Dget_type(ds.get()), "H5Dget_type"), H5Tclose};
        const std::string fixed = FixedString(*text, H5Tget_size(type.get()));
        CheckStatus(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, a.dxpl_.get(), fixed.data()), name);
      }
    } catch (const std::exception& e) {
      int ranks = 1;
      MPI_Comm_size(comm, &ranks);
      if (ranks > 1) {
        std::fprintf(stderr, "vibrobed: rank 0: creating '%s': %s; aborting the job\n", path.c_str(), e.what());
        std::fflush(stderr);
        MPI_Abort(comm, 1);
      }
      throw;
    }
  a.Flush();
  MPI_Barrier(comm);
  return a;
}

void Archive::OpenAllDatasets() {
  dxpl_ = Plist(H5P_DATASET_XFER);
  if (parallel_) CheckStatus(H5Pset_dxpl_mpio(dxpl_.get(), H5FD_MPIO_INDEPENDENT), "H5Pset_dxpl_mpio");
  QuietErrors quiet;
  for (const Column& c : Columns()) {
    if (IsSnapshot(c.shape) && layout_.snapshot_frames == 0) continue;
    if (H5Lexists(file_.get(), c.name, H5P_DEFAULT) <= 0) {
      throw ArchiveError("'" + path_ + "' is corrupt or incomplete: dataset '" + c.name + "' is missing");
    }
    H5Handle ds{H5Dopen2(file_.get(), c.name, H5P_DEFAULT), H5Dclose};
    if (!ds) throw ArchiveError("'" + path_ + "': cannot open dataset '" + c.name + "'");
    datasets_.emplace(c.name, std::move(ds));
  }
}

void Archive::ReadLayout() {
  const hid_t f = file_.get();
  std::string format;
  try {
    format = ReadStringAttribute(f, "format");
  } catch (const ArchiveError&) {
    throw ArchiveError("'" + path_ + "' is an HDF5 file but not a vibrobed archive (no 'format' attribute)");
  }
  if (format != kFormatName) throw ArchiveError("'" + path_ + "' is not a vibrobed archive (format '" + format + "')");
  const std::int64_t version = ReadIntAttribute(f, "schema_version");
  if (version > kSchemaVersion) {
    throw ArchiveError("'" + path_ + "' has archive schema version " + std::to_string(version) +
                       ", newer than this vibrobed (" + std::to_string(kSchemaVersion) + "): use a newer vibrobed");
  }
  if (version < 1) throw ArchiveError("'" + path_ + "' has an invalid schema version");
  layout_.cases = ReadIntAttribute(f, "cases");
  layout_.grid_points = ReadIntAttribute(f, "grid_points");
  layout_.replicas = static_cast<int>(ReadIntAttribute(f, "replicas"));
  layout_.max_periods = static_cast<int>(ReadIntAttribute(f, "max_periods"));
  layout_.max_window = static_cast<int>(ReadIntAttribute(f, "max_window"));
  layout_.flow_nx = static_cast<int>(ReadIntAttribute(f, "flow_nx"));
  layout_.flow_nz = static_cast<int>(ReadIntAttribute(f, "flow_nz"));
  layout_.snapshot_frames = static_cast<int>(ReadIntAttribute(f, "snapshot_frames"));
  layout_.sub_particles = ReadIntAttribute(f, "sub_particles");
  layout_.axis_keys = SplitLines(ReadStringAttribute(f, "axes"));
  if (layout_.cases < 0 || layout_.grid_points < 0 || layout_.max_periods < 1) {
    throw ArchiveError("'" + path_ + "' has an inconsistent layout");
  }
}

Archive Archive::Open(const std::string& path, MPI_Comm comm) {
  Archive a;
  a.path_ = path;
  a.parallel_ = true;
  H5Handle fapl = Plist(H5P_FILE_ACCESS);
  CheckStatus(H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), "H5Pset_fapl_mpio");
  {
    QuietErrors quiet;
    a.file_ = H5Handle{H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()), H5Fclose};
  }
  if (!a.file_) throw ArchiveError("cannot open '" + path + "' as an HDF5 archive (missing, truncated or not HDF5)");
  a.ReadLayout();
  a.OpenAllDatasets();
  H5Handle ds{Check(H5Dopen2(a.file_.get(), "attempts/case_id", H5P_DEFAULT), "attempts"), H5Dclose};
  return a;
}

Archive Archive::OpenReadOnly(const std::string& path) {
  Archive a;
  a.path_ = path;
  {
    QuietErrors quiet;
    if (H5Fis_hdf5(path.c_str()) <= 0) {
      throw ArchiveError("cannot open '" + path + "' as an HDF5 archive (missing, truncated or not HDF5)");
    }
    a.file_ = H5Handle{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  }
  if (!a.file_) throw ArchiveError("cannot open '" + path + "' as an HDF5 archive (missing, truncated or not HDF5)");
  a.ReadLayout();
  a.OpenAllDatasets();
  ValidateContents(path, a.layout_, a.file_.get());
  return a;
}

hid_t Archive::Dataset(const std::string& name) const {
  auto it = datasets_.find(name);
  if (it == datasets_.end()) throw ArchiveError("archive has no dataset '" + name + "'");
  return it->second.get();
}

std::string Archive::ReadString(const std::string& dataset) const {
  QuietErrors quiet;
  H5Handle ds{H5Dopen2(file_.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose};
  if (!ds) throw ArchiveError("'" + path_ + "' has no dataset '" + dataset + "'");
  H5Handle type{Check(H5Dget_type(ds.get()), "H5Dget_type"), H5Tclose};
  std::string value(H5Tget_size(type.get()), '\0');
  CheckStatus(H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.data()), "read " + dataset);
  value.resize(std::strlen(value.c_str()));
  return value;
}

std::string Archive::RootAttribute(const std::string& name) const {
  return ReadStringAttribute(file_.get(), name.c_str());
}

namespace {

// Writes `count` elements of a row slab starting at [row, 0, ...] of a dataset.
void WriteRowSlab(hid_t ds, hid_t mem_type, hid_t dxpl, std::int64_t row, const void* data, std::size_t count,
                  const char* name) {
  H5Handle file_space{Check(H5Dget_space(ds), "H5Dget_space"), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(file_space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(file_space.get(), dims.data(), nullptr);
  std::vector<hsize_t> start(dims.size(), 0), block(dims);
  start[0] = static_cast<hsize_t>(row);
  block[0] = 1;
  hsize_t per_row = 1;
  for (std::size_t k = 1; k < dims.size(); ++k) per_row *= dims[k];
  if (static_cast<hsize_t>(row) >= dims[0]) throw ArchiveError(std::string("row out of range in ") + name);
  if (count > per_row) count = per_row;
  if (count == 0) return;
  // Write the first `count` elements of the row (a prefix in row-major order).
  if (count != per_row && dims.size() > 2) throw ArchiveError(std::string("partial row in ") + name);
  if (dims.size() == 2) block[1] = count;
  CheckStatus(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, block.data(), nullptr),
              "select hyperslab");
  const hsize_t mem_dims[1] = {count};
  H5Handle mem_space = Space(1, mem_dims);
  CheckStatus(H5Dwrite(ds, mem_type, mem_space.get(), file_space.get(), dxpl, data), std::string("write ") + name);
}

}  // namespace

void Archive::WriteRunning(std::int64_t case_id, int rank, const std::string& host, double start_time) {
  const std::int32_t status = static_cast<std::int32_t>(CaseStatus::kRunning);
  const std::int32_t r = rank;
  const std::string h = FixedString(host, kHostLength);
  WriteRowSlab(Dataset("cases/worker_rank"), H5T_NATIVE_INT32, dxpl_.get(), case_id, &r, 1, "worker_rank");
  H5Handle host_type = StringType(kHostLength);
  WriteRowSlab(Dataset("cases/host"), host_type.get(), dxpl_.get(), case_id, h.data(), 1, "host");
  WriteRowSlab(Dataset("cases/start_time"), H5T_NATIVE_DOUBLE, dxpl_.get(), case_id, &start_time, 1, "start_time");
  WriteRowSlab(Dataset("cases/status"), H5T_NATIVE_INT32, dxpl_.get(), case_id, &status, 1, "status");
}

void Archive::WriteResult(std::int64_t case_id, const CaseResult& r, int rank, const std::string& host,
                          double start_time, double end_time) {
  const hid_t dxpl = dxpl_.get();
  auto f64 = [&](const char* name, double v) {
    WriteRowSlab(Dataset(name), H5T_NATIVE_DOUBLE, dxpl, case_id, &v, 1, name);
  };
  auto i64 = [&](const char* name, std::int64_t v) {
    WriteRowSlab(Dataset(name), H5T_NATIVE_INT64, dxpl, case_id, &v, 1, name);
  };
  auto i32 = [&](const char* name, std::int32_t v) {
    WriteRowSlab(Dataset(name), H5T_NATIVE_INT32, dxpl, case_id, &v, 1, name);
  };
  auto u64 = [&](const char* name, std::uint64_t v) {
    WriteRowSlab(Dataset(name), H5T_NATIVE_UINT64, dxpl, case_id, &v, 1, name);
  };
  auto row = [&](const char* name, const std::vector<double>& v) {
    if (!v.empty()) WriteRowSlab(Dataset(name), H5T_NATIVE_DOUBLE, dxpl, case_id, v.data(), v.size(), name);
  };
  i32("cases/worker_rank", rank);
  {
    const std::string h = FixedString(host, kHostLength);
    H5Handle type = StringType(kHostLength);
    WriteRowSlab(Dataset("cases/host"), type.get(), dxpl, case_id, h.data(), 1, "host");
  }
  f64("cases/start_time", start_time);
  f64("cases/end_time", end_time);
  f64("cases/wall_s", r.wall_s);
  f64("cases/timed_wall_s", r.timed_wall_s);
  i64("cases/steps", r.steps);
  i64("cases/settle_steps", r.settle_steps);
  i64("cases/fail_step", r.fail_step);
  f64("cases/dt", r.dt);
  f64("cases/sub_particle_steps_per_s", r.sub_particle_steps_per_s);
  u64("cases/state_hash", r.state_hash);
  f64("cases/final_kinetic_energy", r.final_kinetic_energy);
  f64("cases/initial_delta_z", r.initial_delta_z);
  f64("cases/delta_z_mean", r.delta_z_mean);
  f64("cases/delta_z_sem", r.delta_z_sem);
  i32("cases/delta_z_samples", r.delta_z_samples);
  f64("cases/z_outside_mean", r.z_outside_mean);
  row("cases/strobe_time", r.strobe_time);
  row("cases/z_inside", r.z_inside);
  row("cases/z_outside", r.z_outside);
  row("cases/delta_z", r.delta_z);
  i32("cases/window_periods", r.window_periods);
  f64("cases/I", r.I);
  f64("cases/I_per_period", r.I_per_period);
  row("cases/I_period", r.I_period);
  row("cases/gross_period", r.gross_period);
  if (r.flow_nx == layout_.flow_nx && r.flow_nz == layout_.flow_nz) {
    row("cases/flow_jx", r.flow_jx);
    row("cases/flow_jz", r.flow_jz);
    row("cases/displacement_x", r.displacement_x);
    row("cases/displacement_z", r.displacement_z);
  }
  const std::vector<double> overlap(r.monitors.max_overlap.begin(), r.monitors.max_overlap.end());
  row("cases/max_overlap", overlap);
  f64("cases/max_spring_strain", r.monitors.max_spring_strain);
  i64("cases/containment_activations", r.monitors.containment_activations);
  i32("cases/max_grains_outside", r.monitors.max_grains_outside);
  i32("cases/max_tunnelling", r.monitors.max_tunnelling);
  f64("cases/mean_tunnelling", r.monitors.mean_tunnelling);
  i32("cases/max_below_bottom", r.monitors.max_below_bottom);
  i32("cases/max_folded_grains", r.monitors.max_folded_grains);
  f64("cases/energy_residual", r.monitors.energy_residual);
  i64("cases/neighbour_builds", r.monitors.neighbour_builds);
  const std::vector<double> profile(r.profile.seconds.begin(), r.profile.seconds.end());
  row("cases/profile_s", profile);
  if (layout_.snapshot_frames > 0 && !r.snapshots.empty()) {
    const std::size_t frames =
        std::min<std::size_t>(r.snapshots.size(), static_cast<std::size_t>(layout_.snapshot_frames));
    std::vector<double> times, vz;
    for (std::size_t k = 0; k < frames; ++k) {
      times.push_back(r.snapshots[k].time);
      vz.push_back(r.snapshots[k].vessel_z);
    }
    row("cases/snapshot_time", times);
    row("cases/snapshot_vessel_z", vz);
    const std::size_t n = static_cast<std::size_t>(layout_.sub_particles);
    for (const auto& [name, member] :
         {std::pair{"cases/snapshot_x", &Snapshot::x}, std::pair{"cases/snapshot_z", &Snapshot::z},
          std::pair{"cases/snapshot_vx", &Snapshot::vx}, std::pair{"cases/snapshot_vz", &Snapshot::vz}}) {
      std::vector<double> block(static_cast<std::size_t>(layout_.snapshot_frames) * n, kNaN);
      for (std::size_t k = 0; k < frames; ++k) {
        const std::vector<double>& v = r.snapshots[k].*member;
        std::copy_n(v.begin(), std::min(n, v.size()), block.begin() + static_cast<std::ptrdiff_t>(k * n));
      }
      row(name, block);
    }
  }
}

void Archive::WriteStatus(std::int64_t case_id, CaseStatus status, const std::string& reason) {
  const std::string text = FixedString(reason, kReasonLength);
  H5Handle type = StringType(kReasonLength);
  WriteRowSlab(Dataset("cases/reason"), type.get(), dxpl_.get(), case_id, text.data(), 1, "reason");
  const std::int32_t s = static_cast<std::int32_t>(status);
  WriteRowSlab(Dataset("cases/status"), H5T_NATIVE_INT32, dxpl_.get(), case_id, &s, 1, "status");
}

void Archive::WriteAttempt(std::int64_t slot, const AttemptRecord& at) {
  const hid_t dxpl = dxpl_.get();
  const std::int32_t run = at.run, outcome = at.outcome, rank = at.worker_rank;
  WriteRowSlab(Dataset("attempts/run"), H5T_NATIVE_INT32, dxpl, slot, &run, 1, "attempts/run");
  WriteRowSlab(Dataset("attempts/outcome"), H5T_NATIVE_INT32, dxpl, slot, &outcome, 1, "attempts/outcome");
  WriteRowSlab(Dataset("attempts/worker_rank"), H5T_NATIVE_INT32, dxpl, slot, &rank, 1, "attempts/worker_rank");
  const std::string reason = FixedString(at.reason, kReasonLength), host = FixedString(at.host, kHostLength);
  H5Handle reason_type = StringType(kReasonLength), host_type = StringType(kHostLength);
  WriteRowSlab(Dataset("attempts/reason"), reason_type.get(), dxpl, slot, reason.data(), 1, "attempts/reason");
  WriteRowSlab(Dataset("attempts/host"), host_type.get(), dxpl, slot, host.data(), 1, "attempts/host");
  WriteRowSlab(Dataset("attempts/start_time"), H5T_NATIVE_DOUBLE, dxpl, slot, &at.start_time, 1, "attempts/start_time");
  WriteRowSlab(Dataset("attempts/end_time"), H5T_NATIVE_DOUBLE, dxpl, slot, &at.end_time, 1, "attempts/end_time");
  WriteRowSlab(Dataset("attempts/wall_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &at.wall_s, 1, "attempts/wall_s");
  WriteRowSlab(Dataset("attempts/write_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &at.write_s, 1, "attempts/write_s");
  WriteRowSlab(Dataset("attempts/case_id"), H5T_NATIVE_INT64, dxpl, slot, &at.case_id, 1, "attempts/case_id");
}

void Archive::WriteAttemptOutcome(std::int64_t slot, int outcome, const std::string& reason) {
  const std::int32_t o = outcome;
  const std::string text = FixedString(reason, kReasonLength);
  H5Handle type = StringType(kReasonLength);
  WriteRowSlab(Dataset("attempts/reason"), type.get(), dxpl_.get(), slot, text.data(), 1, "attempts/reason");
  WriteRowSlab(Dataset("attempts/outcome"), H5T_NATIVE_INT32, dxpl_.get(), slot, &o, 1, "attempts/outcome");
}

void Archive::WriteRun(std::int64_t slot, const RunRecord& run) {
  const hid_t dxpl = dxpl_.get();
  auto str = [&](const char* name, const std::string& s, std::size_t size) {
    const std::string fixed = FixedString(s, size);
    H5Handle type = StringType(size);
    WriteRowSlab(Dataset(name), type.get(), dxpl, slot, fixed.data(), 1, name);
  };
  str("runs/kind", run.kind, 16);
  str("runs/command", run.command, kCommandLength);
  str("runs/git_commit", run.git_commit, kHostLength);
  WriteRowSlab(Dataset("runs/start_time"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.start_time, 1, "runs/start_time");
  WriteRowSlab(Dataset("runs/end_time"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.end_time, 1, "runs/end_time");
  const std::int32_t ranks = run.ranks, code = run.exit_code;
  WriteRowSlab(Dataset("runs/ranks"), H5T_NATIVE_INT32, dxpl, slot, &ranks, 1, "runs/ranks");
  WriteRowSlab(Dataset("runs/exit_code"), H5T_NATIVE_INT32, dxpl, slot, &code, 1, "runs/exit_code");
  WriteRowSlab(Dataset("runs/setup_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.setup_s, 1, "runs/setup_s");
  WriteRowSlab(Dataset("runs/finalise_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.finalise_s, 1, "runs/finalise_s");
  WriteRowSlab(Dataset("runs/scheduler_busy_s"), H5T_NATIVE_DOUBLE, dxpl, slot, &run.scheduler_busy_s, 1,
               "runs/scheduler_busy_s");
}

void Archive::WriteAggregates(const std::vector<Aggregate>& aggregates) {
  const std::size_t g = aggregates.size();
  std::vector<double> dzm(g), dzsd(g), dzsem(g), im(g), isd(g), isem(g);
  std::vector<std::int32_t> dzn(g), in(g), done(g), failed(g);
  for (std::size_t k = 0; k < g; ++k) {
    dzm[k] = aggregates[k].delta_z_mean;
    dzsd[k] = aggregates[k].delta_z_sd;
    dzsem[k] = aggregates[k].delta_z_sem;
    dzn[k] = aggregates[k].delta_z_n;
    im[k] = aggregates[k].I_mean;
    isd[k] = aggregates[k].I_sd;
    isem[k] = aggregates[k].I_sem;
    in[k] = aggregates[k].I_n;
    done[k] = aggregates[k].done;
    failed[k] = aggregates[k].failed;
  }
  auto write = [&](const char* name, hid_t type, const void* data) {
    CheckStatus(H5Dwrite(Dataset(name), type, H5S_ALL, H5S_ALL, dxpl_.get(), data), std::string("write ") + name);
  };
  write("aggregates/delta_z_mean", H5T_NATIVE_DOUBLE, dzm.data());
  write("aggregates/delta_z_sd", H5T_NATIVE_DOUBLE, dzsd.data());
  write("aggregates/delta_z_sem", H5T_NATIVE_DOUBLE, dzsem.data());
  write("aggregates/delta_z_n", H5T_NATIVE_INT32, dzn.data());
  write("aggregates/I_mean", H5T_NATIVE_DOUBLE, im.data());
  write("aggregates/I_sd", H5T_NATIVE_DOUBLE, isd.data());
  write("aggregates/I_sem", H5T_NATIVE_DOUBLE, isem.data());
  write("aggregates/I_n", H5T_NATIVE_INT32, in.data());
  write("aggregates/done", H5T_NATIVE_INT32, done.data());
  write("aggregates/failed", H5T_NATIVE_INT32, failed.data());
}

namespace {
std::int64_t Rows(hid_t ds) {
  H5Handle space{Check(H5Dget_space(ds), "H5Dget_space"), H5Sclose};
  hsize_t dims[1] = {0};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  return static_cast<std::int64_t>(dims[0]);
}
template <typename T>
std::vector<T> ReadAll(hid_t ds, hid_t type, hid_t dxpl) {
  H5Handle space{Check(H5Dget_space(ds), "H5Dget_space"), H5Sclose};
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<T> values(static_cast<std::size_t>(std::max<hssize_t>(0, n)));
  if (!values.empty()) CheckStatus(H5Dread(ds, type, H5S_ALL, H5S_ALL, dxpl, values.data()), "read");
  return values;
}
std::vector<std::string> ReadStrings(hid_t ds, std::size_t size, hid_t dxpl) {
  H5Handle type = StringType(size);
  std::vector<char> raw = [&] {
    H5Handle space{Check(H5Dget_space(ds), "H5Dget_space"), H5Sclose};
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    std::vector<char> r(static_cast<std::size_t>(n) * size);
    if (!r.empty()) CheckStatus(H5Dread(ds, type.get(), H5S_ALL, H5S_ALL, dxpl, r.data()), "read strings");
    return r;
  }();
  std::vector<std::string> out;
  for (std::size_t k = 0; k < raw.size(); k += size) out.emplace_back(raw.data() + k, strnlen(raw.data() + k, size));
  return out;
}
}  // namespace

std::int64_t Archive::attempt_rows() const { return Rows(Dataset("attempts/case_id")); }
std::int64_t Archive::run_rows() const { return Rows(Dataset("runs/kind")); }

std::vector<std::int64_t> Archive::ReadAttemptCaseIds() const {
  return ReadAll<std::int64_t>(Dataset("attempts/case_id"), H5T_NATIVE_INT64, dxpl_.get());
}
std::vector<int> Archive::ReadAttemptOutcomes() const {
  return ReadAll<int>(Dataset("attempts/outcome"), H5T_NATIVE_INT32, dxpl_.get());
}

std::int64_t Archive::FirstFreeAttempt() const {
  const std::vector<std::int64_t> ids = ReadAttemptCaseIds();
  std::int64_t last_used = -1;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] >= 0) last_used = static_cast<std::int64_t>(k);
  }
  return last_used + 1;
}

std::int64_t Archive::ReserveRows(std::int64_t free_attempts) {
  // Every rank computes the same sizes from the same file, so the collective extents agree.
  const std::int64_t first_free = FirstFreeAttempt();
  const std::int64_t need = first_free + free_attempts;
  const std::int64_t have = attempt_rows();
  if (need > have) {
    const hsize_t rows[1] = {static_cast<hsize_t>(need)};
    for (const Column& c : Columns()) {
      if (c.shape == ColumnShape::kAttempts) CheckStatus(H5Dset_extent(Dataset(c.name), rows), "extend attempts");
    }
  }
  // A run row is taken when its kind is non-empty.
  std::vector<std::string> kinds = ReadStrings(Dataset("runs/kind"), 16, dxpl_.get());
  std::int64_t run = 0;
  while (run < static_cast<std::int64_t>(kinds.size()) && !kinds[static_cast<std::size_t>(run)].empty()) ++run;
  if (run >= static_cast<std::int64_t>(kinds.size())) {
    const hsize_t rows[1] = {static_cast<hsize_t>(run + 1)};
    for (const Column& c : Columns()) {
      if (c.shape == ColumnShape::kRuns) CheckStatus(H5Dset_extent(Dataset(c.name), rows), "extend runs");
    }
  }
  Flush();
  return run;
}

std::vector<int> Archive::ReadStatus() const {
  return ReadAll<int>(Dataset("cases/status"), H5T_NATIVE_INT32, dxpl_.get());
}

std::vector<std::uint64_t> Archive::ReadStateHashes() const {
  return ReadAll<std::uint64_t>(Dataset("cases/state_hash"), H5T_NATIVE_UINT64, dxpl_.get());
}

std::vector<double> Archive::ReadColumn(const std::string& dataset) const {
  return ReadAll<double>(Dataset(dataset), H5T_NATIVE_DOUBLE, dxpl_.get());
}

CaseSummary Archive::ReadSummary() const {
  CaseSummary s;
  s.status = ReadStatus();
  s.grid_index = ReadAll<std::int64_t>(Dataset("cases/grid_index"), H5T_NATIVE_INT64, dxpl_.get());
  s.replica = ReadAll<int>(Dataset("cases/replica"), H5T_NATIVE_INT32, dxpl_.get());
  s.delta_z_mean = ReadColumn("cases/delta_z_mean");
  s.I = ReadColumn("cases/I");
  s.reason = ReadStrings(Dataset("cases/reason"), kReasonLength, dxpl_.get());
  const std::vector<double> flat = ReadColumn("cases/params");
  const std::size_t axes = std::max<std::size_t>(1, layout_.axis_keys.size());
  for (std::size_t c = 0; c < s.status.size(); ++c) {
    s.params.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(c * axes),
                          flat.begin() + static_cast<std::ptrdiff_t>((c + 1) * axes));
  }
  return s;
}

std::vector<Aggregate> Archive::ReadAggregates() const {
  const auto dzm = ReadColumn("aggregates/delta_z_mean"), dzsd = ReadColumn("aggregates/delta_z_sd"),
             dzsem = ReadColumn("aggregates/delta_z_sem"), im = ReadColumn("aggregates/I_mean"),
             isd = ReadColumn("aggregates/I_sd"), isem = ReadColumn("aggregates/I_sem");
  const auto dzn = ReadAll<int>(Dataset("aggregates/delta_z_n"), H5T_NATIVE_INT32, dxpl_.get());
  const auto in = ReadAll<int>(Dataset("aggregates/I_n"), H5T_NATIVE_INT32, dxpl_.get());
  const auto done = ReadAll<int>(Dataset("aggregates/done"), H5T_NATIVE_INT32, dxpl_.get());
  const auto failed = ReadAll<int>(Dataset("aggregates/failed"), H5T_NATIVE_INT32, dxpl_.get());
  std::vector<Aggregate> out(dzm.size());
  for (std::size_t g = 0; g < out.size(); ++g) {
    out[g] = {dzm[g], dzsd[g], dzsem[g], dzn[g], im[g], isd[g], isem[g], in[g], done[g], failed[g]};
  }
  return out;
}

void Archive::Flush() { CheckStatus(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "H5Fflush"); }

void Archive::Close() {
  datasets_.clear();
  dxpl_.Reset();
  file_.Reset();
}

std::vector<Aggregate> ComputeAggregates(const CaseSummary& s, std::int64_t grid_points) {
  std::vector<Aggregate> out(static_cast<std::size_t>(grid_points));
  std::vector<std::vector<double>> dz(out.size()), flux(out.size());
  std::vector<int> done(out.size(), 0), failed(out.size(), 0);
  for (std::size_t c = 0; c < s.status.size(); ++c) {
    const auto g = static_cast<std::size_t>(s.grid_index[c]);
    if (g >= out.size()) continue;
    if (s.status[c] == static_cast<int>(CaseStatus::kDone)) {
      ++done[g];
      dz[g].push_back(s.delta_z_mean[c]);
      flux[g].push_back(s.I[c]);
    } else if (s.status[c] == static_cast<int>(CaseStatus::kFailed)) {
      ++failed[g];
    }
  }
  for (std::size_t g = 0; g < out.size(); ++g) {
    const SampleStats a = Describe(dz[g]);
    const SampleStats b = Describe(flux[g]);
    out[g] = {a.mean, a.sd, a.sem, a.n, b.mean, b.sd, b.sem, b.n, done[g], failed[g]};
  }
  return out;
}

}  // namespace vibrobed::archive
