// Opening and closing an archive; the layout read back from its root attributes.
#include "vibrobed/archive/archive.hpp"

#include <hdf5.h>  // the parallel build: H5Pset_fapl_mpio, H5Pset_dxpl_mpio
#include <sys/stat.h>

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
  std::int64_t version = 0;
  try {
    version = ReadIntAttribute(f, "schema_version");
  } catch (const ArchiveError& e) {
    throw ArchiveError("'" + path_ + "' is corrupt: " + e.what());
  }
  if (version > kSchemaVersion) {
    throw ArchiveError("'" + path_ + "' has archive schema version " + std::to_string(version) +
                       ", newer than this vibrobed (" + std::to_string(kSchemaVersion) + "): use a newer vibrobed");
  }
  if (version < 1) throw ArchiveError("'" + path_ + "' has an invalid schema version");
  layout_.schema_version = static_cast<int>(version);
  try {
    ReadLayoutAttributes();
  } catch (const ArchiveError& e) {
    throw ArchiveError("'" + path_ + "' is corrupt: " + e.what());
  }
}

void Archive::ReadLayoutAttributes() {
  const hid_t f = h5_->file.get();
  // Every root attribute is checked to be one integer (or one string) before it
  // is read, and every count is checked to fit the int it is kept in.
  auto count = [&](const char* name, std::int64_t max) {
    const std::int64_t v = ReadIntAttribute(f, name);
    if (v < 0 || v > max) throw ArchiveError(std::string("attribute '") + name + "' is out of range");
    return v;
  };
  constexpr std::int64_t kIntMax = 2147483647;
  const int version = layout_.schema_version;
  layout_.cases = count("cases", std::int64_t{1} << 40);
  layout_.grid_points = count("grid_points", std::int64_t{1} << 40);
  layout_.replicas = static_cast<int>(count("replicas", kIntMax));
  layout_.max_periods = static_cast<int>(count("max_periods", kIntMax));
  layout_.max_window = static_cast<int>(count("max_window", kIntMax));
  layout_.flow_nx = static_cast<int>(count("flow_nx", kIntMax));
  layout_.flow_nz = static_cast<int>(count("flow_nz", kIntMax));
  layout_.snapshot_frames = static_cast<int>(count("snapshot_frames", kIntMax));
  layout_.sub_particles = count("sub_particles", std::int64_t{1} << 40);
  // Added with schema version 2.
  layout_.adaptive_rounds = version >= 2 ? static_cast<int>(count("adaptive_rounds", kIntMax)) : 0;
  layout_.axis_keys = SplitLines(ReadStringAttribute(f, "axes"));
  (void)ReadStringAttribute(f, "campaign_name");  // checked here: status and every command read it
  if (layout_.max_periods < 1) throw ArchiveError("the layout is inconsistent (max_periods < 1)");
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
    // A FIFO would block the open for ever, a device or directory is no archive.
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
      throw ArchiveError("'" + path + "' is not a regular file (a directory, FIFO, socket or device)");
    }
  }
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
  // The provenance texts each one fixed-length string (ReadString checks it).
  (void)a.ReadString("provenance/campaign_text");
  (void)a.ReadString("provenance/scene_text");
  return a;
}

void Archive::Flush() { CheckStatus(H5Fflush(h5_->file.get(), H5F_SCOPE_GLOBAL), "H5Fflush"); }

void Archive::Close() {
  if (h5_) h5_->Close();
}

}  // namespace vibrobed::archive
