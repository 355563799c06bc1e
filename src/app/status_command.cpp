// vibrobed status ARCHIVE: progress, failures by parameter, aggregates. No MPI.
#include <cmath>
#include <cstdio>
#include <map>

#include "commands.hpp"
#include "json_summary.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/campaign/runner.hpp"

namespace vibrobed::app {
namespace {

std::string ParamLabel(const std::vector<std::string>& keys, const std::vector<double>& values) {
  std::string label;
  for (std::size_t a = 0; a < keys.size() && a < values.size(); ++a) {
    char v[64];
    std::snprintf(v, sizeof v, "%g", values[a]);
    label += (label.empty() ? "" : " ") + keys[a] + "=" + v;
  }
  return label.empty() ? "(single point)" : label;
}

std::string PlusMinus(double mean, double sem) {
  char text[64];
  if (!std::isfinite(mean)) return "-";
  if (std::isfinite(sem)) {
    std::snprintf(text, sizeof text, "%.3f +- %.3f", mean, sem);
  } else {
    std::snprintf(text, sizeof text, "%.3f", mean);
  }
  return text;
}

// Committed rows whose checksum no longer matches, on stderr (status still reports).
void WarnCorruptRows(const archive::Archive& a) {
  const std::vector<std::int64_t> bad = a.CorruptRows();
  if (bad.empty()) return;
  std::string ids;
  for (std::size_t k = 0; k < bad.size() && k < 20; ++k) ids += (k ? " " : "") + std::to_string(bad[k]);
  std::fprintf(stderr, "vibrobed: warning: %zu case row(s) of '%s' no longer match their checksum (case %s%s): "
               "see 'vibrobed verify', recompute with 'vibrobed rerun --corrupt'\n",
               bad.size(), a.path().c_str(), ids.c_str(), bad.size() > 20 ? " ..." : "");
}

}  // namespace

int PrintStatus(const std::string& path, bool json) {
  try {
    const archive::Archive a = archive::Archive::OpenReadOnly(path);
    WarnCorruptRows(a);
    const archive::Layout& l = a.layout();
    const archive::CaseSummary s = a.ReadSummary();
    // From the case rows, not /aggregates: an interrupted campaign has none yet.
    const std::vector<archive::Aggregate> agg = archive::ComputeAggregates(s, l.grid_points);
    const std::vector<double> grid = a.ReadColumn("grid/params");
    int counts[4] = {0, 0, 0, 0};
    for (int st : s.status) {
      if (st >= 0 && st < 4) ++counts[st];
    }
    // Failures grouped by their grid point.
    std::map<std::int64_t, std::vector<std::size_t>> failures;
    for (std::size_t c = 0; c < s.status.size(); ++c) {
      if (s.status[c] == static_cast<int>(CaseStatus::kFailed)) failures[s.grid_index[c]].push_back(c);
    }
    const std::size_t axes = std::max<std::size_t>(1, l.axis_keys.size());
    auto grid_values = [&](std::int64_t g) {
      return std::vector<double>(grid.begin() + static_cast<std::ptrdiff_t>(g * axes),
                                 grid.begin() + static_cast<std::ptrdiff_t>((g + 1) * axes));
    };
    const std::string name = a.RootAttribute("campaign_name");
    if (json) {
      std::printf(
          "{\"archive\":%s,\"campaign\":%s,\"cases\":%lld,\"pending\":%d,\"running\":%d,\"done\":%d,\"failed\":%d,"
          "\"complete\":%s,\"aggregates\":[",
          JsonString(path).c_str(), JsonString(name).c_str(), static_cast<long long>(l.cases), counts[0], counts[1],
          counts[2], counts[3], counts[0] + counts[1] == 0 ? "true" : "false");
      for (std::size_t g = 0; g < agg.size(); ++g) {
        const auto& r = agg[g];
        std::printf("%s{\"grid_index\":%zu,\"params\":[", g ? "," : "", g);
        const auto v = grid_values(static_cast<std::int64_t>(g));
        for (std::size_t k = 0; k < l.axis_keys.size(); ++k)
          std::printf("%s%s", k ? "," : "", JsonNumber(v[k]).c_str());
        std::printf(
            "],\"delta_z_mean\":%s,\"delta_z_sd\":%s,\"delta_z_sem\":%s,\"delta_z_n\":%d,\"I_mean\":%s,"
            "\"I_sd\":%s,\"I_sem\":%s,\"I_n\":%d,\"done\":%d,\"failed\":%d}",
            JsonNumber(r.delta_z_mean).c_str(), JsonNumber(r.delta_z_sd).c_str(), JsonNumber(r.delta_z_sem).c_str(),
            r.delta_z_n, JsonNumber(r.I_mean).c_str(), JsonNumber(r.I_sd).c_str(), JsonNumber(r.I_sem).c_str(), r.I_n,
            r.done, r.failed);
      }
      std::printf("]}\n");
      return 0;
    }
    std::printf("archive  %s  (campaign '%s', %lld cases = %lld grid points x %d replicas)\n", path.c_str(),
                name.c_str(), static_cast<long long>(l.cases), static_cast<long long>(l.grid_points), l.replicas);
    std::printf("progress %d done, %d failed, %d running, %d pending%s\n", counts[2], counts[3], counts[1], counts[0],
                counts[0] + counts[1] == 0 ? "  (complete)" : "  (incomplete: vibrobed resume continues it)");
    if (!failures.empty()) {
      std::printf("\nfailures by parameter\n");
      for (const auto& [g, cases] : failures) {
        std::printf("  %s: %zu failed\n", ParamLabel(l.axis_keys, grid_values(g)).c_str(), cases.size());
        for (std::size_t c : cases) std::printf("    case %zu: %s\n", c, s.reason[c].c_str());
      }
    }
    std::printf("\naggregates over finished replicas (mean +- sem)\n");
    std::printf("  %-40s %-22s %-26s %s\n", "grid point", "delta z", "I", "done/failed");
    for (std::size_t g = 0; g < agg.size(); ++g) {
      const auto& r = agg[g];
      std::printf(
          "  %-40s %-22s %-26s %d/%d\n", ParamLabel(l.axis_keys, grid_values(static_cast<std::int64_t>(g))).c_str(),
          PlusMinus(r.delta_z_mean, r.delta_z_sem).c_str(), PlusMinus(r.I_mean, r.I_sem).c_str(), r.done, r.failed);
    }
    return 0;
  } catch (const archive::ArchiveError& e) {
    std::fprintf(stderr, "vibrobed: %s\n", e.what());
    return campaign::kExitBadInput;
  }
}

}  // namespace vibrobed::app
