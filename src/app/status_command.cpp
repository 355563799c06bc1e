// vibrobed status ARCHIVE: progress, failures, per-case stationarity, and per
// grid point the aggregates with their checks (docs/STATISTICS.md). No MPI.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "bed_status.hpp"
#include "commands.hpp"
#include "json_summary.hpp"
#include "shown.hpp"
#include "vibrobed/archive/archive.hpp"
#include "vibrobed/archive/bound_columns.hpp"
#include "vibrobed/campaign/axis_text.hpp"
#include "vibrobed/campaign/runner.hpp"
#include "vibrobed/core/case_result.hpp"
#include "vibrobed/core/measure/stationarity.hpp"

namespace vibrobed::app {
namespace {

using Json = nlohmann::ordered_json;

// One letter per aggregate flag bit (AggregateFlag), for the table.
constexpr char kFlagLetters[] = {'F', 'D', 'M', 'T', 'R', 'X'};
constexpr int kFlagBits = 6;

// One line per flag, for the legend under the table (docs/STATISTICS.md 2).
const char* FlagExplanation(int bit) {
  switch (bit) {
    case 0:
      return "failures: more than 10% of the replicas failed; the mean is over the survivors and may be biased";
    case 1:
      return "drift: the replicas' window halves disagree (p < 0.01, delta z or I): the window is not stationary";
    case 2:
      return "memory: the window's delta z depends on the initial delta z (slope p < 0.01): the preparation shows";
    case 3:
      return "target_missed: adaptive replicas stopped (max_replicas or failure limit) above the sem target";
    case 4:
      return "few_replicas: fewer than 3 done replicas: no honest sem and no test (use 8 or more replicas)";
    default:
      return "modified: a replica ran with a physics override (rerun --set --allow-physics-change)";
  }
}

const char* DecisionName(int decision) {
  switch (static_cast<archive::AdaptiveOutcome>(decision)) {
    case archive::AdaptiveOutcome::kStart:
      return "start";
    case archive::AdaptiveOutcome::kMore:
      return "more";
    case archive::AdaptiveOutcome::kTargetMet:
      return "target met";
    case archive::AdaptiveOutcome::kMaxReplicas:
      return "max_replicas";
    case archive::AdaptiveOutcome::kFailureLimit:
      return "failure limit";
    default:
      return "not reached";
  }
}

// A boolean or string value as written in the campaign (tube.columns=false), not its stored index.
std::string ParamLabel(const std::vector<std::string>& keys, const std::vector<double>& values,
                       const campaign::AxisTexts& texts) {
  std::string label;
  for (std::size_t a = 0; a < keys.size() && a < values.size(); ++a) {
    label +=
        fmt::format("{}{}={}", label.empty() ? "" : " ", keys[a], campaign::AxisValueText(texts, keys[a], values[a]));
  }
  return label.empty() ? "(single point)" : label;
}

std::string PlusMinus(double mean, double sem) {
  if (!std::isfinite(mean)) return "-";
  return std::isfinite(sem) ? fmt::format("{:.3f} +- {:.3f}", mean, sem) : fmt::format("{:.3f}", mean);
}

std::string P(double p) { return std::isfinite(p) ? fmt::format("{:.2g}", p) : "-"; }

std::string FlagLetters(int flags) {
  std::string s;
  for (int bit = 0; bit < kFlagBits; ++bit) s += (flags & (1 << bit)) ? kFlagLetters[bit] : '.';
  return s;
}

// The last decision of each grid point (or none).
struct LastDecision {
  int round = -1;
  archive::AdaptiveDecision decision;
};


// I against its noise floor (docs/STATISTICS.md 6) and the soft model's limits per grid point.
template <class GridValues>
void PrintNoiseAndLimits(const std::vector<std::string>& axis_keys, const campaign::AxisTexts& texts,
                         const std::vector<archive::Aggregate>& agg, const GridValues& grid_values) {
  bool any = false;
  for (const auto& r : agg) any = any || std::isfinite(r.I_noise_floor_mean);
  if (!any) return;  // schema 2, or no flow measured
  std::printf("\nconvection above the noise floor, and model limits (mean over replicas; docs/STATISTICS.md 6)\n");
  std::printf("  %-36s %-10s %-20s %-7s %-9s %-12s\n", "grid point", "floor", "I - floor", "I/floor", "folded",
              "contain/T");
  for (std::size_t g = 0; g < agg.size(); ++g) {
    const auto& r = agg[g];
    const double ratio = r.I_noise_floor_mean > 0 ? r.I_mean / r.I_noise_floor_mean : std::nan("");
    const bool above = std::isfinite(r.I_excess_sem) && r.I_excess_mean > 2.0 * r.I_excess_sem;
    std::printf("  %-36s %-10s %-20s %-7s %-9s %-12s\n", ParamLabel(axis_keys, grid_values(g), texts).c_str(),
                fmt::format("{:.0f}", r.I_noise_floor_mean).c_str(),
                (PlusMinus(r.I_excess_mean, r.I_excess_sem) + (above ? " *" : "")).c_str(),
                fmt::format("{:.2f}", ratio).c_str(), fmt::format("{:.2f}%", 100.0 * r.folded_fraction_mean).c_str(),
                fmt::format("{:.0f}", r.containment_per_period_mean).c_str());
  }
  std::printf("  * I - floor above 2 sem (the study reports also ask for 10%% of the floor, the estimate's "
              "systematic error); folded: grains folded, mean over strobes; contain/T: containment activations "
              "per period\n");
}

// Committed rows whose checksum no longer matches, on stderr (status still reports).
void WarnCorruptRows(const archive::Archive& a) {
  const std::vector<std::int64_t> bad = a.CorruptRows();
  if (bad.empty()) return;
  std::string ids;
  for (std::size_t k = 0; k < bad.size() && k < 20; ++k) ids += (k ? " " : "") + std::to_string(bad[k]);
  spdlog::warn("warning: {} case row(s) of '{}' no longer match their checksum (case {}{}): see 'vibrobed verify', "
               "recompute with 'vibrobed rerun --corrupt'",
               bad.size(), Shown(a.path()), ids, bad.size() > 20 ? " ..." : "");
}

}  // namespace

int PrintStatus(const std::string& path, bool json) {
  try {
    const archive::Archive a = archive::Archive::OpenReadOnly(path);
    WarnCorruptRows(a);
    const archive::Layout& l = a.layout();
    const archive::CaseSummary s = a.ReadSummary();
    // From the case rows, not /aggregates: an interrupted campaign has none yet.
    std::vector<archive::Aggregate> agg = archive::ComputeAggregates(s, l.grid_points);
    const std::vector<double> grid = a.ReadColumn("grid/params");
    const campaign::AxisTexts texts = campaign::ArchiveAxisTexts(a);
    std::array<int, kCaseStatusNames.size()> counts{};  // per status code
    for (int st : s.status) {
      if (st >= 0 && st < static_cast<int>(counts.size())) ++counts[static_cast<std::size_t>(st)];
    }
    const auto count = [&counts](CaseStatus status) { return counts[static_cast<std::size_t>(status)]; };
    const bool complete = count(CaseStatus::kPending) + count(CaseStatus::kRunning) == 0;
    const std::size_t axes = std::max<std::size_t>(1, l.axis_keys.size());
    auto grid_values = [&](std::size_t g) {
      return std::vector<double>(grid.begin() + static_cast<std::ptrdiff_t>(g * axes),
                                 grid.begin() + static_cast<std::ptrdiff_t>((g + 1) * axes));
    };
    std::vector<LastDecision> last(agg.size());
    if (l.adaptive_rounds > 0) {
      const auto rounds = a.ReadAdaptive();
      for (std::size_t r = 0; r < rounds.size(); ++r) {
        for (std::size_t g = 0; g < rounds[r].size() && g < last.size(); ++g) {
          if (rounds[r][g].decision != static_cast<int>(archive::AdaptiveOutcome::kNotReached)) {
            last[g] = {static_cast<int>(r), rounds[r][g]};
          }
        }
      }
      // As the runner marks the aggregates it writes (MarkTargetsMissed): stopped above the target.
      for (std::size_t g = 0; g < agg.size(); ++g) {
        const int d = last[g].decision.decision;
        if (last[g].round >= 0 && (d == static_cast<int>(archive::AdaptiveOutcome::kMaxReplicas) ||
                                   d == static_cast<int>(archive::AdaptiveOutcome::kFailureLimit))) {
          agg[g].flags |= archive::kAggregateTargetMissed;
        }
      }
    }
    int flagged = 0, per_flag[kFlagBits] = {0};
    for (const auto& r : agg) {
      if (r.flags != 0) ++flagged;
      for (int bit = 0; bit < kFlagBits; ++bit) per_flag[bit] += (r.flags >> bit) & 1;
    }
    std::map<std::string, int> reasons;
    std::vector<std::size_t> failed_cases, nonstationary_cases, modified_cases;
    for (std::size_t c = 0; c < s.status.size(); ++c) {
      if (s.status[c] == static_cast<int>(CaseStatus::kFailed)) {
        failed_cases.push_back(c);
        ++reasons[s.reason[c]];
      }
      if (s.status[c] == static_cast<int>(CaseStatus::kDone) && c < s.stationarity_flags.size() &&
          s.stationarity_flags[c] != 0) {
        nonstationary_cases.push_back(c);
      }
      if (c < s.modified.size() && s.modified[c] != 0) modified_cases.push_back(c);
    }
    std::string state = complete ? "complete" : "incomplete";
    if (flagged > 0) state += fmt::format(", {} of {} grid points flagged", flagged, agg.size());
    if (count(CaseStatus::kFailed) > 0) state += fmt::format(", {} cases failed", count(CaseStatus::kFailed));
    const std::string name = a.RootAttribute("campaign_name");
    const std::vector<std::vector<BedGridValue>> bed = BedByGridPoint(a, s, l.grid_points);
    if (json) {
      Json j;
      j["archive"] = path;
      j["campaign"] = name;
      j["schema_version"] = l.schema_version;
      j["axes"] = l.axis_keys;
      j["cases"] = l.cases;
      j["grid_points"] = l.grid_points;
      j["replicas"] = l.replicas;
      j["adaptive"] = l.adaptive_rounds > 0;
      for (std::size_t code = 0; code < counts.size(); ++code) j[std::string(kCaseStatusNames[code])] = counts[code];
      j["complete"] = complete;
      j["state"] = state;
      j["flagged_grid_points"] = flagged;
      Json flag_counts = Json::object();
      for (int bit = 0; bit < kFlagBits; ++bit)
        flag_counts[archive::AggregateFlagNames(1 << bit).at(0)] = per_flag[bit];
      j["flag_counts"] = flag_counts;
      j["failure_reasons"] = reasons;
      Json failures = Json::array();
      for (std::size_t c : failed_cases) {
        failures.push_back(
            {{"case", c}, {"grid_index", s.grid_index[c]}, {"replica", s.replica[c]}, {"reason", s.reason[c]}});
      }
      j["failures"] = failures;
      Json nonstationary = Json::array();
      for (std::size_t c : nonstationary_cases) {
        nonstationary.push_back(
            {{"case", c},
             {"grid_index", s.grid_index[c]},
             {"replica", s.replica[c]},
             {"delta_z", StationarityFlagNames(static_cast<std::uint32_t>(s.stationarity_flags[c]) & 0xffu)},
             {"I_period", StationarityFlagNames(static_cast<std::uint32_t>(s.stationarity_flags[c]) >> kIFlagShift)}});
      }
      j["nonstationary_cases"] = nonstationary;
      j["modified_cases"] = modified_cases;
      Json rows = Json::array();
      for (std::size_t g = 0; g < agg.size(); ++g) {
        const auto& r = agg[g];
        const auto v = grid_values(g);
        Json point = Json::object(), point_text = Json::object();
        for (std::size_t k = 0; k < l.axis_keys.size(); ++k) {
          point[l.axis_keys[k]] = JsonNumber(v[k]);  // a boolean or string axis: its index (docs/ARCHIVE.md)
          point_text[l.axis_keys[k]] = campaign::AxisValueText(texts, l.axis_keys[k], v[k]);
        }
        Json row;
        row["grid_index"] = g;
        row["params"] = Json::array();
        for (std::size_t k = 0; k < l.axis_keys.size(); ++k) row["params"].push_back(JsonNumber(v[k]));
        row["point"] = point;
        row["point_text"] = point_text;
        for (const archive::AggregateColumn& c : archive::AggregateColumns()) {
          if (c.field == archive::AggregateField(&archive::Aggregate::flags)) continue;  // by name, below
          const std::string key(archive::ColumnKey(c.name));
          if (const auto* f64 = std::get_if<double archive::Aggregate::*>(&c.field)) {
            row[key] = JsonNumber(r.**f64);
          } else {
            row[key] = r.*std::get<int archive::Aggregate::*>(c.field);
          }
        }
        row["flags"] = archive::AggregateFlagNames(r.flags);
        row["flag_bits"] = r.flags;
        if (g < bed.size() && !bed[g].empty()) row["bed"] = BedStatusJson(bed[g]);
        if (l.adaptive_rounds > 0) {
          const LastDecision& d = last[g];
          row["adaptive"] = d.round < 0 ? Json(nullptr)
                                        : Json{{"round", d.round},
                                               {"decision", DecisionName(d.decision.decision)},
                                               {"requested", d.decision.requested},
                                               {"done", d.decision.done},
                                               {"failed", d.decision.failed},
                                               {"delta_z_sem", JsonNumber(d.decision.delta_z_sem)},
                                               {"I_sem", JsonNumber(d.decision.I_sem)}};
        }
        rows.push_back(row);
      }
      j["aggregates"] = rows;
      std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
      return 0;
    }
    std::printf("archive  %s  (campaign '%s', %lld cases = %lld grid points x %d %sreplicas)\n", path.c_str(),
                name.c_str(), static_cast<long long>(l.cases), static_cast<long long>(l.grid_points), l.replicas,
                l.adaptive_rounds > 0 ? "adaptive " : "");
    if (!l.axis_keys.empty()) {
      std::string keys;
      for (const auto& k : l.axis_keys) keys += (keys.empty() ? "" : ", ") + k;
      std::printf("axes     %s\n", keys.c_str());
    }
    std::printf("progress %d done, %d failed, %d running, %d pending", count(CaseStatus::kDone),
                count(CaseStatus::kFailed), count(CaseStatus::kRunning), count(CaseStatus::kPending));
    if (count(CaseStatus::kReserved) > 0)
      std::printf(", %d reserved (adaptive replicas not requested)", count(CaseStatus::kReserved));
    std::printf("  (%s%s)\n", state.c_str(), complete ? "" : ": vibrobed resume continues it");
    if (!failed_cases.empty()) {
      std::printf("\nfailures by reason\n");
      for (const auto& [reason, n] : reasons) std::printf("  %3d x %s\n", n, reason.c_str());
      std::printf("failures by parameter\n");
      std::map<std::int64_t, std::vector<std::size_t>> by_point;
      for (std::size_t c : failed_cases) by_point[s.grid_index[c]].push_back(c);
      for (const auto& [g, cases] : by_point) {
        std::printf("  %s: %zu failed\n",
                    ParamLabel(l.axis_keys, grid_values(static_cast<std::size_t>(g)), texts).c_str(), cases.size());
        for (std::size_t c : cases) std::printf("    case %zu: %s\n", c, s.reason[c].c_str());
      }
    }
    if (!nonstationary_cases.empty()) {
      std::printf("\n%zu done case(s) not stationary (docs/STATISTICS.md 1.4): ", nonstationary_cases.size());
      for (std::size_t k = 0; k < nonstationary_cases.size() && k < 20; ++k) {
        std::printf("%s%zu", k ? ", " : "case ", nonstationary_cases[k]);
      }
      std::printf("%s\n", nonstationary_cases.size() > 20 ? ", ..." : "");
      std::printf(
          "  (drift: the window's halves differ by > 3 sem; late_transient: the transient found in the data "
          "ends late in the window; few_samples: the window is too short to tell; status --json lists "
          "each case's flags)\n");
    }
    if (!modified_cases.empty()) {
      std::printf("\n%zu case(s) modified by a physics override (see the rerun runs in /runs/command)\n",
                  modified_cases.size());
    }
    std::printf("\naggregates over finished replicas (mean +- sem over replicas)\n");
    std::printf("  %-36s %-20s %-24s %-7s %-6s %-6s %-18s %-6s%s\n", "grid point", "delta z", "I", "done/f", "p(dz)",
                "p(I)", "memory slope", "flags", l.adaptive_rounds > 0 ? " adaptive" : "");
    for (std::size_t g = 0; g < agg.size(); ++g) {
      const auto& r = agg[g];
      const std::string memory = std::isfinite(r.memory_slope) ? fmt::format("{:+.2f}+-{:.2f} p{}", r.memory_slope,
                                                                             r.memory_slope_se, P(r.memory_p))
                                                               : "-";
      std::printf("  %-36s %-20s %-24s %-7s %-6s %-6s %-18s %-6s",
                  ParamLabel(l.axis_keys, grid_values(g), texts).c_str(),
                  PlusMinus(r.delta_z_mean, r.delta_z_sem).c_str(), PlusMinus(r.I_mean, r.I_sem).c_str(),
                  fmt::format("{}/{}", r.done, r.failed).c_str(), P(r.delta_z_halves_p).c_str(),
                  P(r.I_halves_p).c_str(), memory.c_str(), FlagLetters(r.flags).c_str());
      if (l.adaptive_rounds > 0) {
        std::printf(" %s",
                    last[g].round < 0
                        ? "-"
                        : fmt::format("{} (round {})", DecisionName(last[g].decision.decision), last[g].round).c_str());
      }
      std::printf("\n");
    }
    PrintNoiseAndLimits(l.axis_keys, texts, agg, grid_values);
    {
      std::vector<std::string> labels;
      for (std::size_t g = 0; g < agg.size(); ++g) labels.push_back(ParamLabel(l.axis_keys, grid_values(g), texts));
      std::printf("%s", BedStatusText(bed, labels).c_str());
    }
    std::printf("\np(dz), p(I): the replicas' window-halves test (docs/STATISTICS.md 2.1); memory slope +- se and "
                "its p (2.2)\n");
    std::printf("flags (docs/STATISTICS.md 2; '.' = not raised)\n");
    for (int bit = 0; bit < kFlagBits; ++bit) std::printf("  %c %s\n", kFlagLetters[bit], FlagExplanation(bit));
    const double n = static_cast<double>(agg.size());
    std::printf("\nmemory flagged at %d of %zu grid points (%.2g expected by chance at p < %g)\n", per_flag[2],
                agg.size(), archive::kAggregateSignificance * n, archive::kAggregateSignificance);
    std::printf("drift flagged at %d of %zu grid points (up to %.2g expected by chance: two tests at p < %g)\n",
                per_flag[1], agg.size(), 2 * archive::kAggregateSignificance * n, archive::kAggregateSignificance);
    if (per_flag[0] + per_flag[3] + per_flag[4] + per_flag[5] > 0) {
      std::printf("failures at %d, target_missed at %d, few_replicas at %d, modified at %d grid points\n", per_flag[0],
                  per_flag[3], per_flag[4], per_flag[5]);
    }
    return 0;
  } catch (const archive::ArchiveError& e) {
    spdlog::error("{}", e.what());
    return campaign::kExitBadInput;
  }
}

}  // namespace vibrobed::app
