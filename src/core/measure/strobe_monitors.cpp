#include "strobe_monitors.hpp"

#include <algorithm>
#include <cmath>

namespace vibrobed {

int CountTunnelling(const ParticleArrays& p, const PairList& pairs, double rc) {
  int count = 0;
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const int i = pairs.i[q], j = pairs.j[q];
    if (p.kind[i] == p.kind[j]) continue;
    if (std::hypot(p.x[j] - p.x[i], p.z[j] - p.z[i]) < rc) ++count;
  }
  return count;
}

int CountBelowBottom(const ParticleArrays& p, double bottom) {
  return static_cast<int>(std::count_if(p.z.begin(), p.z.end(), [bottom](double z) { return z < bottom; }));
}

int CountFoldedGrains(const ParticleArrays& p, double arm) {
  const double arm2 = arm * arm;
  int count = 0;
  for (std::size_t b = 0; b + 4 < p.size(); b += 5) {
    const double x13 = p.x[b + 1] - p.x[b + 3], z13 = p.z[b + 1] - p.z[b + 3];
    const double x24 = p.x[b + 2] - p.x[b + 4], z24 = p.z[b + 2] - p.z[b + 4];
    if (std::min(x13 * x13 + z13 * z13, x24 * x24 + z24 * z24) < arm2) ++count;
  }
  return count;
}

int CountGrainsOutside(const ParticleArrays& p, int per_grain, double width, double bottom) {
  int count = 0;
  for (std::size_t i = 0; i < p.size(); i += per_grain) {
    if (p.x[i] < 0.0 || p.x[i] > width || p.z[i] < bottom) ++count;
  }
  return count;
}

}  // namespace vibrobed
