// Reads of the archive: provenance texts, root attributes, attempt and run
// rows, the case summary, aggregates and single columns.
#include <cmath>
#include <cstring>
#include <limits>
#include <variant>

#include "archive_handles.hpp"
#include "column_storage.hpp"
#include "h5_util.hpp"
#include "schema.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/archive/bound_columns.hpp"

namespace vibrobed::archive {

std::string Archive::ReadString(const std::string& dataset) const {
  QuietErrors quiet;
  H5Handle ds{H5Dopen2(h5_->file.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose};
  if (!ds) throw ArchiveError("'" + path_ + "' has no dataset '" + dataset + "'");
  H5Handle type{Check(H5Dget_type(ds.get()), "H5Dget_type"), H5Tclose};
  H5Handle space{Check(H5Dget_space(ds.get()), "H5Dget_space"), H5Sclose};
  // One fixed-length string, of a size checked before anything is allocated.
  const std::size_t size = H5Tget_size(type.get());
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0 ||
      H5Sget_simple_extent_npoints(space.get()) != 1 || size == 0 || size > kMaxStringAttribute) {
    throw ArchiveError("'" + path_ + "' is corrupt: dataset '" + dataset + "' is not one fixed-length string");
  }
  std::string value(size, '\0');
  CheckStatus(H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.data()), "read " + dataset);
  value.resize(std::strlen(value.c_str()));
  return value;
}

std::string Archive::RootAttribute(const std::string& name) const {
  try {
    return ReadStringAttribute(h5_->file.get(), name.c_str());
  } catch (const ArchiveError& e) {
    throw ArchiveError("'" + path_ + "' is corrupt: " + e.what());
  }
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
  // A dataset newer than the file's schema version reads as missing values.
  if (!h5_->datasets.contains(dataset)) {
    for (const Column& c : Columns()) {
      if (dataset == c.name && c.since > layout_.schema_version) {
        return std::vector<double>(static_cast<std::size_t>(DimsOf(c.shape, layout_)[0]), kNaN);
      }
    }
  }
  return ReadAll<double>(h5_->Dataset(dataset), H5T_NATIVE_DOUBLE, h5_->dxpl.get());
}

namespace {
std::vector<int> AsInts(const std::vector<double>& v) {
  std::vector<int> out(v.size(), 0);
  for (std::size_t k = 0; k < v.size(); ++k) out[k] = std::isfinite(v[k]) ? static_cast<int>(v[k]) : 0;
  return out;
}
}  // namespace

CaseSummary Archive::ReadSummary() const {
  CaseSummary s;
  s.status = ReadStatus();
  s.grid_index = ReadAll<std::int64_t>(h5_->Dataset("cases/grid_index"), H5T_NATIVE_INT64, h5_->dxpl.get());
  s.replica = ReadAll<int>(h5_->Dataset("cases/replica"), H5T_NATIVE_INT32, h5_->dxpl.get());
  s.delta_z_mean = ReadColumn("cases/delta_z_mean");
  s.I = ReadColumn("cases/I");
  s.initial_delta_z = ReadColumn("cases/initial_delta_z");
  s.delta_z_halves_diff = ReadColumn("cases/delta_z_halves_diff");
  s.I_period_halves_diff = ReadColumn("cases/I_period_halves_diff");
  s.I_noise_floor = ReadColumn("cases/I_noise_floor");
  if (layout_.schema_version >= 4) {
    // Rows that extend copied from an archive before schema 4 have no plateau: their
    // floor is the older block-sign estimate (docs/STATISTICS.md 6). It stays in the
    // file, but is left out of the aggregates rather than averaged with the new one.
    const std::vector<double> plateau = ReadColumn("cases/I_noise_plateau");
    for (std::size_t c = 0; c < s.I_noise_floor.size() && c < plateau.size(); ++c) {
      if (!std::isfinite(plateau[c])) s.I_noise_floor[c] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  s.folded_fraction = ReadColumn("cases/folded_fraction");
  s.containment_per_period = ReadColumn("cases/containment_per_period");
  s.stationarity_flags = AsInts(ReadColumn("cases/stationarity_flags"));
  s.modified = AsInts(ReadColumn("cases/modified"));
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
  std::vector<Aggregate> out(static_cast<std::size_t>(layout_.grid_points));
  for (const AggregateColumn& c : AggregateColumns()) {
    const std::vector<double> v = ReadColumn(c.name);
    if (const auto* f64 = std::get_if<double Aggregate::*>(&c.field)) {
      for (std::size_t g = 0; g < out.size() && g < v.size(); ++g) out[g].**f64 = v[g];
    } else {
      const std::vector<int> i32 = AsInts(v);
      const auto member = std::get<int Aggregate::*>(c.field);
      for (std::size_t g = 0; g < out.size() && g < i32.size(); ++g) out[g].*member = i32[g];
    }
  }
  return out;
}

std::vector<std::vector<AdaptiveDecision>> Archive::ReadAdaptive() const {
  std::vector<std::vector<AdaptiveDecision>> rounds;
  if (layout_.adaptive_rounds == 0) return rounds;
  const auto g = static_cast<std::size_t>(layout_.grid_points);
  const std::vector<int> requested = AsInts(ReadColumn("adaptive/requested")), decision = AsInts(ReadColumn("adaptive/decision")),
                         done = AsInts(ReadColumn("adaptive/done")), failed = AsInts(ReadColumn("adaptive/failed"));
  const std::vector<double> dzsem = ReadColumn("adaptive/delta_z_sem"), isem = ReadColumn("adaptive/I_sem");
  rounds.assign(static_cast<std::size_t>(layout_.adaptive_rounds), std::vector<AdaptiveDecision>(g));
  for (std::size_t r = 0; r < rounds.size(); ++r) {
    for (std::size_t k = 0; k < g; ++k) {
      const std::size_t i = r * g + k;
      if (i >= decision.size()) break;
      rounds[r][k] = {requested[i], decision[i], done[i], failed[i], dzsem[i], isem[i]};
    }
  }
  return rounds;
}

}  // namespace vibrobed::archive
