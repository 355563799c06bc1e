// Archive::Create: the file, its layout (groups and root attributes), every
// dataset allocated early with its fill value, and the plan rows rank 0 writes.
#include <hdf5.h>  // the parallel build: H5Pset_fapl_mpio, H5Pset_dxpl_mpio

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "archive_handles.hpp"
#include "column_storage.hpp"
#include "h5_util.hpp"
#include "schema.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {
namespace {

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

double Now() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

// The groups, and the root attributes that say what the file is and its layout.
void CreateLayout(hid_t file, const Layout& layout, const Provenance& provenance) {
  for (const char* group : {"cases", "grid", "aggregates", "attempts", "runs", "provenance", "adaptive"}) {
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
  WriteIntAttribute(file, "adaptive_rounds", layout.adaptive_rounds);
  WriteStringAttribute(file, "axes", JoinLines(layout.axis_keys));
  WriteStringAttribute(file, "campaign_seed", std::to_string(provenance.campaign_seed));
}

// One dataset of the schema table: contiguous (or chunked when it grows),
// allocated and filled at creation so a killed job leaves a complete file.
void CreateColumn(hid_t file, const Column& c, const Layout& layout) {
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
  // Status starts pending and a case unmodified (0); other integers -1: not written.
  const std::int64_t fill_i64 =
      std::string(c.name) == "cases/status" || std::string(c.name) == "cases/modified" ? 0 : -1;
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
  // The checksum names what it covers, in order, so readers need no copy of the schema order.
  if (std::string(c.name) == kRowChecksumColumn) {
    WriteStringAttribute(ds.get(), "columns", JoinLines(RowChecksumColumns(layout)));
  }
  if (c.enum_text != nullptr) WriteStringAttribute(ds.get(), "enum", c.enum_text());
}

// Every dataset of the layout, then the provenance texts and attributes.
void CreateDatasets(hid_t file, const Layout& layout, const Provenance& provenance) {
  for (const Column& c : Columns()) {
    if (!IsPresent(c, layout)) continue;
    CreateColumn(file, c, layout);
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
}

// The rows known before any case runs: the case table, the grid and the texts.
void WritePlan(const detail::ArchiveHandles& h5, const Layout& layout, const Provenance& provenance,
               const std::vector<CasePlan>& plans, const std::vector<std::vector<double>>& grid_params) {
  const auto n = static_cast<std::size_t>(layout.cases);
  std::vector<std::int64_t> ids(n), grid(n);
  std::vector<std::int32_t> replica(n), status(n);
  std::vector<std::uint64_t> seeds(n);
  std::vector<double> gamma(n), omega(n), dc(n);
  const std::size_t axes = std::max<std::size_t>(1, layout.axis_keys.size());
  std::vector<double> params(n * axes, kNaN);
  for (std::size_t c = 0; c < n; ++c) {
    ids[c] = static_cast<std::int64_t>(c);
    grid[c] = plans[c].grid_index;
    replica[c] = plans[c].replica;
    seeds[c] = plans[c].seed;
    status[c] = static_cast<std::int32_t>(plans[c].reserved ? CaseStatus::kReserved : CaseStatus::kPending);
    gamma[c] = plans[c].gamma;
    omega[c] = plans[c].omega;
    dc[c] = plans[c].dc;
    for (std::size_t k = 0; k < plans[c].params.size(); ++k) params[c * axes + k] = plans[c].params[k];
  }
  auto write_all = [&](const char* name, hid_t type, const void* data) {
    CheckStatus(H5Dwrite(h5.Dataset(name), type, H5S_ALL, H5S_ALL, h5.dxpl.get(), data), std::string("write ") + name);
  };
  write_all("cases/case_id", H5T_NATIVE_INT64, ids.data());
  write_all("cases/grid_index", H5T_NATIVE_INT64, grid.data());
  write_all("cases/replica", H5T_NATIVE_INT32, replica.data());
  write_all("cases/seed", H5T_NATIVE_UINT64, seeds.data());
  write_all("cases/status", H5T_NATIVE_INT32, status.data());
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
    H5Handle ds{Check(H5Dopen2(h5.file.get(), name, H5P_DEFAULT), name), H5Dclose};
    H5Handle type{Check(H5Dget_type(ds.get()), "H5Dget_type"), H5Tclose};
    const std::string fixed = FixedString(*text, H5Tget_size(type.get()));
    CheckStatus(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, h5.dxpl.get(), fixed.data()), name);
  }
}

}  // namespace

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
    a.h5_->file = H5Handle{H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl.get()), H5Fclose};
  }
  if (!a.h5_->file) throw ArchiveError("cannot create archive '" + path + "' (exists or directory not writable)");
  const hid_t file = a.h5_->file.get();
  CreateLayout(file, layout, provenance);
  CreateDatasets(file, layout, provenance);
  a.OpenAllDatasets();

  // Rank 0 alone writes the plan. If that fails, unwinding would close the file,
  // a collective step the other ranks never join: with more ranks, abort the job.
  if (rank == 0) try {
      WritePlan(*a.h5_, layout, provenance, plans, grid_params);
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

}  // namespace vibrobed::archive
