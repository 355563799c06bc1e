#include "bed_columns.hpp"

#include <deque>
#include <limits>
#include <string>

namespace vibrobed::archive {
namespace {

// Column names are const char*: their strings live here for the process.
std::deque<std::string>& Names() {
  static std::deque<std::string> names;
  return names;
}

const char* Keep(std::string s) { return Names().emplace_back(std::move(s)).c_str(); }

std::vector<Column> Build() {
  std::vector<Column> out;
  out.push_back({"cases/bed_phases", ColumnType::kF64, ColumnShape::kCases, "1",
                 "phases per period of the bed measurements (measure.phases); -1: none measured", kBedColumnsSince});
  for (const BedScalar& s : BedScalars()) {
    const char* units = Keep(s.units);
    out.push_back({Keep("cases/" + s.name), ColumnType::kF64, ColumnShape::kCases, units,
                   Keep(s.description + " (measurement \"" + std::string(s.measurement) + "\")"), kBedColumnsSince});
    out.push_back({Keep("cases/" + s.name + "_sem"), ColumnType::kF64, ColumnShape::kCases, units,
                   Keep("correlation-aware sem of " + s.name + " over the window periods"), kBedColumnsSince});
    out.push_back({Keep("cases/" + s.name + "_phase"), ColumnType::kF64, ColumnShape::kCaseMeasurePhases, units,
                   Keep(s.name + " per phase k / bed_phases (fields) or phase bin (forces, flux); NaN beyond"),
                   kBedColumnsSince});
  }
  return out;
}

}  // namespace

const std::vector<Column>& BedColumns() {
  static const std::vector<Column> columns = Build();
  return columns;
}

void ForEachBedValue(const CaseResult& r, const std::function<void(const char*, double)>& scalar,
                     const std::function<void(const char*, const std::vector<double>&)>& row) {
  if (r.bed.phases <= 0) return;
  const std::vector<Column>& columns = BedColumns();
  scalar(columns[0].name, r.bed.phases);
  std::size_t c = 1;
  for (const BedScalar& s : BedScalars()) {
    const PhaseSeries& series = s.Of(r.bed);
    scalar(columns[c++].name, series.mean);
    scalar(columns[c++].name, series.sem);
    std::vector<double> phases(kMaxMeasurePhases, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0; k < series.phase_mean.size() && k < phases.size(); ++k) phases[k] = series.phase_mean[k];
    row(columns[c++].name, phases);
  }
}

}  // namespace vibrobed::archive
