// Reads of the archive: provenance texts, root attributes, attempt and run
// rows, the case summary, aggregates and single columns.
#include <cstring>

#include "archive_handles.hpp"
#include "h5_util.hpp"
#include "vibrobed/archive/archive.hpp"

namespace vibrobed::archive {

std::string Archive::ReadString(const std::string& dataset) const {
  QuietErrors quiet;
  H5Handle ds{H5Dopen2(h5_->file.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose};
  if (!ds) throw ArchiveError("'" + path_ + "' has no dataset '" + dataset + "'");
  H5Handle type{Check(H5Dget_type(ds.get()), "H5Dget_type"), H5Tclose};
  std::string value(H5Tget_size(type.get()), '\0');
  CheckStatus(H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.data()), "read " + dataset);
  value.resize(std::strlen(value.c_str()));
  return value;
}

std::string Archive::RootAttribute(const std::string& name) const {
  return ReadStringAttribute(h5_->file.get(), name.c_str());
}

std::int64_t Archive::attempt_rows() const { return Rows(h5_->Dataset("attempts/case_id")); }
std::int64_t Archive::run_rows() const { return Rows(h5_->Dataset("runs/kind")); }

std::vector<std::int64_t> Archive::ReadAttemptCaseIds() const {
  return ReadAll<std::int64_t>(h5_->Dataset("attempts/case_id"), H5T_NATIVE_INT64, h5_->dxpl.get());
}
std::vector<int> Archive::ReadAttemptOutcomes() const {
  return ReadAll<int>(h5_->Dataset("attempts/outcome"), H5T_NATIVE_INT32, h5_->dxpl.get());
}

std::int64_t Archive::FirstFreeAttempt() const {
  const std::vector<std::int64_t> ids = ReadAttemptCaseIds();
  std::int64_t last_used = -1;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] >= 0) last_used = static_cast<std::int64_t>(k);
  }
  return last_used + 1;
}

std::vector<int> Archive::ReadStatus() const {
  return ReadAll<int>(h5_->Dataset("cases/status"), H5T_NATIVE_INT32, h5_->dxpl.get());
}

std::vector<std::uint64_t> Archive::ReadStateHashes() const {
  return ReadAll<std::uint64_t>(h5_->Dataset("cases/state_hash"), H5T_NATIVE_UINT64, h5_->dxpl.get());
}

std::vector<double> Archive::ReadColumn(const std::string& dataset) const {
  return ReadAll<double>(h5_->Dataset(dataset), H5T_NATIVE_DOUBLE, h5_->dxpl.get());
}

CaseSummary Archive::ReadSummary() const {
  CaseSummary s;
  s.status = ReadStatus();
  s.grid_index = ReadAll<std::int64_t>(h5_->Dataset("cases/grid_index"), H5T_NATIVE_INT64, h5_->dxpl.get());
  s.replica = ReadAll<int>(h5_->Dataset("cases/replica"), H5T_NATIVE_INT32, h5_->dxpl.get());
  s.delta_z_mean = ReadColumn("cases/delta_z_mean");
  s.I = ReadColumn("cases/I");
  s.reason = ReadStrings(h5_->Dataset("cases/reason"), kReasonLength, h5_->dxpl.get());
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
  const auto dzn = ReadAll<int>(h5_->Dataset("aggregates/delta_z_n"), H5T_NATIVE_INT32, h5_->dxpl.get());
  const auto in = ReadAll<int>(h5_->Dataset("aggregates/I_n"), H5T_NATIVE_INT32, h5_->dxpl.get());
  const auto done = ReadAll<int>(h5_->Dataset("aggregates/done"), H5T_NATIVE_INT32, h5_->dxpl.get());
  const auto failed = ReadAll<int>(h5_->Dataset("aggregates/failed"), H5T_NATIVE_INT32, h5_->dxpl.get());
  std::vector<Aggregate> out(dzm.size());
  for (std::size_t g = 0; g < out.size(); ++g) {
    out[g] = {dzm[g], dzsd[g], dzsem[g], dzn[g], im[g], isd[g], isem[g], in[g], done[g], failed[g]};
  }
  return out;
}

}  // namespace vibrobed::archive
