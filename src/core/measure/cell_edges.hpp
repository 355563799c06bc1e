// Exact edges of the flow tracker's cells (flow_tracker.cpp, docs/MODEL.md
// §7.2). A coordinate u lies in cell floor(u / cell), clamped to 0 .. n - 1,
// and a non-finite u / cell in cell 0. A correctly rounded division by a
// positive number is monotone in u, so every cell is an interval of doubles:
// the edges below are its exact ends, found once, and a comparison with them
// gives the same cell as the division without doing it.
#pragma once

#include <vector>

namespace vibrobed {

// n + 1 edges: cell c holds exactly the u in [edges[c], edges[c + 1]) that the
// division puts in c. edges[0] = -inf; edges[k] (0 < k < n) is the least
// double u with u / cell >= k; edges[n] is a finite bound below which u / cell
// cannot overflow (so +inf, and the u whose quotient overflows, which the
// division puts in cell 0, are left to it). Empty when the search cannot
// settle (a cell or n no real scene has): the caller then always divides.
std::vector<double> CellEdges(double cell, int n);

}  // namespace vibrobed
