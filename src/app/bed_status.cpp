#include "bed_status.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "json_summary.hpp"
#include "vibrobed/core/case_result.hpp"
#include "vibrobed/core/measure/bed_measures.hpp"
#include "vibrobed/core/measure/statistics.hpp"

namespace vibrobed::app {
namespace {
// The columns of the text table: the conjecture's comparison inside against outside.
constexpr const char* kShown[] = {"packing_fraction_inside", "packing_fraction_outside", "granular_temperature_inside",
                                  "granular_temperature_outside", "pressure_inside", "pressure_outside",
                                  "tube_force_z_inner", "mouth_flux_up"};
constexpr const char* kHeads[] = {"phi in", "phi out", "T in", "T out", "p in", "p out", "Fz inner", "flux up"};
}  // namespace

std::vector<std::vector<BedGridValue>> BedByGridPoint(const archive::Archive& a, const archive::CaseSummary& s,
                                                      std::int64_t grid_points) {
  std::vector<std::vector<BedGridValue>> out(static_cast<std::size_t>(std::max<std::int64_t>(0, grid_points)));
  if (a.layout().schema_version < 3) return out;
  const std::vector<double> phases = a.ReadColumn("cases/bed_phases");
  bool any = false;
  for (double p : phases) any = any || std::isfinite(p);
  if (!any) return out;
  for (const BedScalar& b : BedScalars()) {
    const std::vector<double> v = a.ReadColumn("cases/" + b.name);
    std::vector<std::vector<double>> per(out.size());
    for (std::size_t c = 0; c < v.size() && c < s.status.size(); ++c) {
      if (s.status[c] != static_cast<int>(CaseStatus::kDone) || !std::isfinite(v[c])) continue;
      const auto g = static_cast<std::size_t>(s.grid_index[c]);
      if (g < per.size()) per[g].push_back(v[c]);
    }
    for (std::size_t g = 0; g < out.size(); ++g) {
      if (per[g].empty()) continue;
      const SampleStats st = Describe(per[g]);
      out[g].push_back({b.name, st.mean, st.sem, st.n});
    }
  }
  return out;
}

std::string BedStatusText(const std::vector<std::vector<BedGridValue>>& bed, const std::vector<std::string>& labels) {
  bool any = false;
  for (const auto& point : bed) any = any || !point.empty();
  if (!any) return "";
  std::string text = "\nbed measurements (mean +- sem over replicas; docs/MEASUREMENTS.md)\n";
  text += fmt::format("  {:<36}", "grid point");
  for (const char* head : kHeads) text += fmt::format(" {:<16}", head);
  text += "\n";
  for (std::size_t g = 0; g < bed.size(); ++g) {
    text += fmt::format("  {:<36}", g < labels.size() ? labels[g] : std::to_string(g));
    for (const char* name : kShown) {
      std::string cell = "-";
      for (const BedGridValue& v : bed[g]) {
        if (v.name == name) cell = std::isfinite(v.sem) ? fmt::format("{:.4g}+-{:.2g}", v.mean, v.sem)
                                                        : fmt::format("{:.4g}", v.mean);
      }
      text += fmt::format(" {:<16}", cell);
    }
    text += "\n";
  }
  return text;
}

nlohmann::ordered_json BedStatusJson(const std::vector<BedGridValue>& point) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const BedGridValue& v : point) j[v.name] = {{"mean", JsonNumber(v.mean)}, {"sem", JsonNumber(v.sem)}, {"n", v.n}};
  return j;
}

}  // namespace vibrobed::app
