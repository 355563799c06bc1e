// The flow tracker's cell edges (src/core/measure/cell_edges.hpp) against the
// division they stand in for: at and beside every edge, at random and at the
// special values, every coordinate inside a cell's edges is in that cell.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "measure/cell_edges.hpp"

namespace vibrobed {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// FlowTracker::CellOf for one coordinate.
int DividedCell(double u, double cell, int n) {
  const double f = std::floor(u / cell);
  return static_cast<int>(std::clamp(std::isfinite(f) ? f : 0.0, 0.0, static_cast<double>(n - 1)));
}

// The cell whose edges hold u, or -1 when none does (NaN, +inf, beyond the top edge).
int EdgedCell(double u, const std::vector<double>& edges) {
  for (std::size_t c = 0; c + 1 < edges.size(); ++c) {
    if (u >= edges[c] && u < edges[c + 1]) return static_cast<int>(c);
  }
  return -1;
}

struct Grid {
  double cell;
  int n;
};
// The paper scene's cell (two centre radii, 6) and cells whose multiples
// round: a tenth, a third, a tiny and a huge one.
const Grid kGrids[] = {{6.0, 30}, {0.1, 27}, {1.0 / 3.0, 40}, {3.7, 1}, {1e-300, 5}, {1e300, 3}, {0.7, 2}};

TEST(CellEdges, EachEdgeIsTheFirstCoordinateOfItsCell) {
  for (const Grid& g : kGrids) {
    const std::vector<double> edges = CellEdges(g.cell, g.n);
    ASSERT_EQ(edges.size(), static_cast<std::size_t>(g.n) + 1) << "cell " << g.cell;
    EXPECT_EQ(edges.front(), -kInf);
    EXPECT_TRUE(std::isfinite(edges.back()));
    for (int k = 1; k < g.n; ++k) {
      const double u = edges[static_cast<std::size_t>(k)];
      EXPECT_EQ(DividedCell(u, g.cell, g.n), k) << "cell " << g.cell << ", edge " << k;
      EXPECT_EQ(DividedCell(std::nextafter(u, -kInf), g.cell, g.n), k - 1) << "cell " << g.cell << ", edge " << k;
    }
    EXPECT_TRUE(std::isfinite(edges.back() / g.cell));
  }
}

TEST(CellEdges, InsideTheEdgesIsTheDividedCell) {
  std::mt19937_64 rng(20261224);
  for (const Grid& g : kGrids) {
    const std::vector<double> edges = CellEdges(g.cell, g.n);
    ASSERT_FALSE(edges.empty());
    std::vector<double> us = {0.0, -0.0, kInf, -kInf, std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
                              std::numeric_limits<double>::denorm_min(), g.cell * g.n, -g.cell};
    for (double e : edges) {
      for (double u = e, k = 0; k < 4 && std::isfinite(u); ++k) {
        us.push_back(u);
        us.push_back(std::nextafter(u, kInf));
        u = std::nextafter(u, -kInf);
      }
    }
    std::uniform_real_distribution<double> across(-2.0 * g.cell * g.n, 3.0 * g.cell * g.n);
    for (int r = 0; r < 20000; ++r) us.push_back(across(rng));
    int edged = 0;
    for (double u : us) {
      const int c = EdgedCell(u, edges);
      if (c < 0) continue;
      ++edged;
      EXPECT_EQ(c, DividedCell(u, g.cell, g.n)) << "cell " << g.cell << ", u " << u;
    }
    EXPECT_GT(edged, 20000) << "the edges must hold nearly every finite coordinate";
  }
}

TEST(CellEdges, UnusableCellsGiveNoEdges) {
  EXPECT_TRUE(CellEdges(0.0, 3).empty());
  EXPECT_TRUE(CellEdges(-1.0, 3).empty());
  EXPECT_TRUE(CellEdges(kInf, 3).empty());
  EXPECT_TRUE(CellEdges(std::numeric_limits<double>::quiet_NaN(), 3).empty());
  EXPECT_TRUE(CellEdges(1.0, 0).empty());
}

}  // namespace
}  // namespace vibrobed
