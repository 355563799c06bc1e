// Grain-grain contacts of one pair class (one rest length), W contacts at a
// time. First the listed pairs in contact are picked out W at a time without
// a branch, then their forces are evaluated W at a time (one per lane) and added in
// contact order, one contact after the other: the forces and sums are the
// same bits for every W. Compiled once per lane width (kernels_lanes*.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "../simd.hpp"
#include "forces.hpp"

namespace vibrobed {
// Internal linkage: each lane TU has its own copy, compiled for its
// instruction set, which no other object can stand in for at link time.
namespace {

template <int W, bool kEnergy, bool kMonitor>
void PairKernel(ParticleArrays& p, const PairBatch& batch, const SpringDashpot& law, ForceSums& sums,
                double& class_max_overlap) {
  using V = Lanes<W>;
  const std::int32_t* __restrict pa = batch.i;
  const std::int32_t* __restrict pb = batch.j;
  const std::size_t m = batch.count;
  const double rest = batch.rest;
  const double* __restrict x = p.x.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vsx.data();
  const double* __restrict vz = p.vsz.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fz = p.fz.data();
  std::int32_t* __restrict contact = batch.contact;
  const double rest2 = rest * rest;
  std::size_t count = 0;
  std::size_t t = 0;  // pairs tested so far
  // W listed pairs at a time, packed to the front by their mask: the test is
  // the scalar one in every lane, so the contacts found and their order are
  // the same for every W. (Scalar loads: the AVX2 gather instruction made the
  // pair phase 1.4x slower on the Zen 5 of docs/PERFORMANCE.md.)
  for (; t + W <= m; t += W) {
    const V dx = Gather<V>(x, pb + t) - Gather<V>(x, pa + t);
    const V dz = Gather<V>(z, pb + t) - Gather<V>(z, pa + t);
    const V d2 = dx * dx + dz * dz;
    count = AppendSelected<W>(contact, count, static_cast<std::int32_t>(t),
                              MaskBits((d2 < rest2) & (d2 >= kMinDistance2)));
  }
  for (; t < m; ++t) {
    const std::size_t a = static_cast<std::size_t>(pa[t]), b = static_cast<std::size_t>(pb[t]);
    const double dx = x[b] - x[a], dz = z[b] - z[a];
    const double d2 = dx * dx + dz * dz;
    contact[count] = static_cast<std::int32_t>(t);
    count += (d2 < rest2) & (d2 >= kMinDistance2);
  }
  double max_overlap = 0.0, elastic = 0.0, lost = 0.0;
  V overlap = {};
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
  for (; c + W <= count; c += W) {
    std::size_t a[W], b[W];
    for (int k = 0; k < W; ++k) {
      const std::size_t q = static_cast<std::size_t>(contact[c + k]);
      a[k] = static_cast<std::size_t>(pa[q]);
      b[k] = static_cast<std::size_t>(pb[q]);
    }
    const V dx = Gather<V>(x, b) - Gather<V>(x, a);
    const V dz = Gather<V>(z, b) - Gather<V>(z, a);
    const V d = Sqrt(dx * dx + dz * dz);
    const V inv = 1.0 / d;
    const V nx = dx * inv, nz = dz * inv;
    const V stretch = d - rest;
    const V vn = (Gather<V>(vx, b) - Gather<V>(vx, a)) * nx + (Gather<V>(vz, b) - Gather<V>(vz, a)) * nz;
    const V f = law.Evaluate(stretch, vn);
    for (int k = 0; k < W; ++k) apply(a[k], b[k], f[k], nx[k], nz[k], stretch[k], vn[k]);
    if constexpr (kMonitor) overlap = Max(overlap, -stretch);
  }
  for (; c < count; ++c) {  // the last count % W contacts, one at a time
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
  // A maximum of non-negative numbers does not depend on the order it is taken in.
  if constexpr (kMonitor) {
    max_overlap = std::max(max_overlap, MaxLane(overlap));
    class_max_overlap = std::max(class_max_overlap, max_overlap);
  }
  if constexpr (kEnergy) {
    sums.elastic += elastic;
    sums.lost += lost;
  }
}

}  // namespace
}  // namespace vibrobed
