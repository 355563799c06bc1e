// The bed measurements of an archive per grid point for `vibrobed status`:
// the mean over done replicas of each case's window mean, with the sem over replicas.
#pragma once

#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vibrobed/archive/archive.hpp"

namespace vibrobed::app {

struct BedGridValue {
  std::string name;
  double mean, sem;
  int n;  // replicas with a finite value
};

// Per grid point, the measured bed scalars (empty when no case measured any).
std::vector<std::vector<BedGridValue>> BedByGridPoint(const archive::Archive& a, const archive::CaseSummary& s,
                                                      std::int64_t grid_points);

// The status table's block ("" when nothing was measured); `labels` name the grid points.
std::string BedStatusText(const std::vector<std::vector<BedGridValue>>& bed, const std::vector<std::string>& labels);
nlohmann::ordered_json BedStatusJson(const std::vector<BedGridValue>& point);

}  // namespace vibrobed::app
