#include "cell_edges.hpp"

#include <cmath>
#include <limits>

namespace vibrobed {

std::vector<double> CellEdges(double cell, int n) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr int kMaxUlpSteps = 64;  // k * cell is within a few ulps of the edge
  if (!(cell > 0.0) || !std::isfinite(cell) || n < 1) return {};
  std::vector<double> edges(static_cast<std::size_t>(n) + 1);
  edges[0] = -kInf;
  for (int k = 1; k < n; ++k) {
    const double target = static_cast<double>(k);
    double u = target * cell;
    int steps = 0;
    // Down until the quotient is below k, then up to the first u whose quotient is k or more.
    while (u / cell >= target && steps < kMaxUlpSteps) {
      u = std::nextafter(u, -kInf);
      ++steps;
    }
    while (u / cell < target && steps < 2 * kMaxUlpSteps) {
      u = std::nextafter(u, kInf);
      ++steps;
    }
    if (!(u / cell >= target) || !(std::nextafter(u, -kInf) / cell < target)) return {};
    edges[static_cast<std::size_t>(k)] = u;
  }
  double top = std::numeric_limits<double>::max();
  while (!std::isfinite(top / cell)) top *= 0.5;  // at most ~1075 halvings for the least positive cell
  if (n > 1 && !(top > edges[static_cast<std::size_t>(n) - 1])) return {};
  edges[static_cast<std::size_t>(n)] = top;
  return edges;
}

}  // namespace vibrobed
