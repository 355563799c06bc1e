// Opening and closing an archive; the layout read back from its root attributes.
#include "vibrobed/archive/archive.hpp"

#include <hdf5.h>  // the parallel build: H5Pset_fapl_mpio, H5Pset_dxpl_mpio

#include <memory>
#include <string>
#include <utility>

#include "archive_handles.hpp"
#include "column_storage.hpp"
#include "h5_util.hpp"
#include "schema.hpp"
#include "validate.hpp"

namespace vibrobed::archive {

namespace detail {

hid_t ArchiveHandles::Dataset(const std::string& name) const {
  auto it = datasets.find(name);
  if (it == datasets.end()) throw ArchiveError("archive has no dataset '" + name + "'");
  return it->second.get();
}

void ArchiveHandles::Close() {
  datasets.clear();
  dxpl.Reset();
  file.Reset();
}

}  // namespace detail

Archive::Archive() : h5_(std::make_unique<detail::ArchiveHandles>()) {}
Archive::Archive(Archive&&) noexcept = default;
Archive& Archive::operator=(Archive&&) noexcept = default;
Archive::~Archive() = default;

void Archive::OpenAllDatasets() {
  h5_->dxpl = Plist(H5P_DATASET_XFER);
  if (parallel_) CheckStatus(H5Pset_dxpl_mpio(h5_->dxpl.get(), H5FD_MPIO_INDEPENDENT), "H5Pset_dxpl_mpio");
  QuietErrors quiet;
  for (const Column& c : Columns()) {
    if (!IsPresent(c, layout_)) continue;
    if (H5Lexists(h5_->file.get(), c.name, H5P_DEFAULT) <= 0) {
      throw ArchiveError("'" + path_ + "' is corrupt or incomplete: dataset '" + c.name + "' is missing");
    }
    H5Handle ds{H5Dopen2(h5_->file.get(), c.name, H5P_DEFAULT), H5Dclose};
    if (!ds) throw ArchiveError("'" + path_ + "': cannot open dataset '" + c.name + "'");
    h5_->datasets.emplace(c.name, std::move(ds));
  }
}

void Archive::ReadLayout() {
  const hid_t f = h5_->file.get();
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
  layout_.schema_version = static_cast<int>(version);
  // Added with schema version 2.
  layout_.adaptive_rounds = version >= 2 ? static_cast<int>(ReadIntAttribute(f, "adaptive_rounds")) : 0;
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
    a.h5_->file = H5Handle{H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()), H5Fclose};
  }
  if (!a.h5_->file)
    throw ArchiveError("cannot open '" + path + "' as an HDF5 archive (missing, truncated or not HDF5)");
  a.ReadLayout();
  a.OpenAllDatasets();
  H5Handle ds{Check(H5Dopen2(a.h5_->file.get(), "attempts/case_id", H5P_DEFAULT), "attempts"), H5Dclose};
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
    a.h5_->file = H5Handle{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  }
  if (!a.h5_->file)
    throw ArchiveError("cannot open '" + path + "' as an HDF5 archive (missing, truncated or not HDF5)");
  a.ReadLayout();
  a.OpenAllDatasets();
  ValidateContents(path, a.layout_, a.h5_->file.get());
  return a;
}

void Archive::Flush() { CheckStatus(H5Fflush(h5_->file.get(), H5F_SCOPE_GLOBAL), "H5Fflush"); }

void Archive::Close() {
  if (h5_) h5_->Close();
}

}  // namespace vibrobed::archive
