// Grain-grain contacts of one pair class (one rest length). First the listed
// pairs in contact are picked out without a branch, then their forces are
// evaluated two at a time (one per lane) and added in contact order.
#include <algorithm>
#include <cmath>

#include "../simd.hpp"
#include "forces.hpp"

namespace vibrobed {

template <bool kEnergy, bool kMonitor>
void PairForces(ParticleArrays& p, const PairList& pairs, int pair_class, double rest, const SpringDashpot& law,
                std::vector<std::int32_t>& contact_scratch, ForceSums& sums, double& class_max_overlap) {
  const std::size_t begin = pairs.ClassBegin(pair_class), end = pairs.ClassEnd(pair_class);
  if (begin == end) return;
  const std::int32_t* __restrict pa = pairs.i.data() + begin;
  const std::int32_t* __restrict pb = pairs.j.data() + begin;
  const std::size_t m = end - begin;
  const double* __restrict x = p.x.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vsx.data();
  const double* __restrict vz = p.vsz.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fz = p.fz.data();
  if (contact_scratch.size() < m) contact_scratch.resize(m);
  std::int32_t* __restrict contact = contact_scratch.data();
  const double rest2 = rest * rest;
  std::size_t count = 0;
  for (std::size_t q = 0; q < m; ++q) {
    const std::size_t a = static_cast<std::size_t>(pa[q]), b = static_cast<std::size_t>(pb[q]);
    const double dx = x[b] - x[a], dz = z[b] - z[a];
    const double d2 = dx * dx + dz * dz;
    contact[count] = static_cast<std::int32_t>(q);
    count += (d2 < rest2) & (d2 >= kMinDistance2);
  }
  double max_overlap = 0.0, elastic = 0.0, lost = 0.0;
  V2 overlap2 = {0.0, 0.0};
  // Adds the force f n on a from b (and its opposite on b), in contact order.
  auto apply = [&](std::size_t a, std::size_t b, double f, double nx, double nz, double stretch, double vn) {
    const double fxq = f * nx, fzq = f * nz;
    fx[a] += fxq;
    fz[a] += fzq;
    fx[b] -= fxq;
    fz[b] -= fzq;
    if constexpr (kEnergy) {
      elastic += law.Energy(stretch);
      lost += law.Dissipation(f, stretch, vn);
    }
  };
  std::size_t c = 0;
  for (; c + 2 <= count; c += 2) {
    const std::size_t q0 = static_cast<std::size_t>(contact[c]), q1 = static_cast<std::size_t>(contact[c + 1]);
    const std::size_t a0 = static_cast<std::size_t>(pa[q0]), b0 = static_cast<std::size_t>(pb[q0]);
    const std::size_t a1 = static_cast<std::size_t>(pa[q1]), b1 = static_cast<std::size_t>(pb[q1]);
    const V2 dx = V2{x[b0], x[b1]} - V2{x[a0], x[a1]};
    const V2 dz = V2{z[b0], z[b1]} - V2{z[a0], z[a1]};
    const V2 d = Sqrt(dx * dx + dz * dz);
    const V2 inv = 1.0 / d;
    const V2 nx = dx * inv, nz = dz * inv;
    const V2 stretch = d - rest;
    const V2 vn = (V2{vx[b0], vx[b1]} - V2{vx[a0], vx[a1]}) * nx + (V2{vz[b0], vz[b1]} - V2{vz[a0], vz[a1]}) * nz;
    const V2 f = law.Evaluate(stretch, vn);
    apply(a0, b0, f[0], nx[0], nz[0], stretch[0], vn[0]);
    apply(a1, b1, f[1], nx[1], nz[1], stretch[1], vn[1]);
    if constexpr (kMonitor) overlap2 = overlap2 < -stretch ? -stretch : overlap2;
  }
  if (c < count) {
    const std::size_t q = static_cast<std::size_t>(contact[c]);
    const std::size_t a = static_cast<std::size_t>(pa[q]), b = static_cast<std::size_t>(pb[q]);
    const double dx = x[b] - x[a], dz = z[b] - z[a];
    const double d = std::sqrt(dx * dx + dz * dz);
    const double inv = 1.0 / d;
    const double nx = dx * inv, nz = dz * inv;
    const double stretch = d - rest;
    const double vn = (vx[b] - vx[a]) * nx + (vz[b] - vz[a]) * nz;
    const double f = law.Evaluate(stretch, vn);
    apply(a, b, f, nx, nz, stretch, vn);
    if constexpr (kMonitor) max_overlap = std::max(max_overlap, -stretch);
  }
  max_overlap = std::max(max_overlap, std::max(overlap2[0], overlap2[1]));
  if constexpr (kMonitor) class_max_overlap = std::max(class_max_overlap, max_overlap);
  if constexpr (kEnergy) {
    sums.elastic += elastic;
    sums.lost += lost;
  }
}

#define VIBROBED_PAIR_FORCES(E, M)                                                                          \
  template void PairForces<E, M>(ParticleArrays&, const PairList&, int, double, const SpringDashpot&, \
                                 std::vector<std::int32_t>&, ForceSums&, double&);
VIBROBED_PAIR_FORCES(false, false)
VIBROBED_PAIR_FORCES(false, true)
VIBROBED_PAIR_FORCES(true, false)
VIBROBED_PAIR_FORCES(true, true)
#undef VIBROBED_PAIR_FORCES

}  // namespace vibrobed
