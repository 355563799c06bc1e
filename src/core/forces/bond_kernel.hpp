// Internal springs of the five-disc grains, W grains per iteration (one in
// each lane; the lanes past the last grain repeat it and are dropped). Each
// grain's forces are summed within its lane, so they are the same bits for
// every W; the energy sums keep two accumulators, even and odd grains, each
// in grain order, as the two-lane kernel always did. Compiled once per lane
// width (kernels_lanes*.cpp).
#pragma once

#include <algorithm>
#include <numbers>
#include <tuple>
#include <utility>

#include "../simd.hpp"
#include "forces.hpp"

namespace vibrobed {
// Internal linkage: each lane TU has its own copy, compiled for its
// instruction set, which no other object can stand in for at link time.
namespace {

template <int W, bool kEnergy>
void BondKernel(ParticleArrays& p, int grain_count, double arm, const SpringDashpot& law, ForceSums& sums,
                double& max_spring_strain) {
  using V = Lanes<W>;
  using M = LaneMask<W>;
  constexpr int kSub = 5;  // sub-particles of a five-disc grain
  const double rest_axial = arm, rest_rim = std::numbers::sqrt2 * arm;
  double* __restrict fx = p.fx.data();
  double* __restrict fz = p.fz.data();
  const double* __restrict x = p.x.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vsx.data();
  const double* __restrict vz = p.vsz.data();
  const V zero = {};
  V max_axial = zero, max_rim = zero;
  double elastic[2] = {0.0, 0.0}, lost[2] = {0.0, 0.0};  // even, odd grains
  for (int g = 0; g < grain_count; g += W) {
    const int live_lanes = std::min(W, grain_count - g);
    std::size_t base[W];
    for (int k = 0; k < W; ++k) base[k] = static_cast<std::size_t>(g + std::min(k, live_lanes - 1)) * kSub;
    V px[5], pz[5], qx[5], qz[5], ax[5], az[5];
    V e_here = zero, l_here = zero;
    for (int s = 0; s < 5; ++s) {
      for (int k = 0; k < W; ++k) {
        px[s][k] = x[base[k] + s];
        pz[s][k] = z[base[k] + s];
        qx[s][k] = vx[base[k] + s];
        qz[s][k] = vz[base[k] + s];
      }
      ax[s] = zero;
      az[s] = zero;
    }
    // One spring in every lane; returns |stretch|. kGuarded: a degenerate
    // spring (d < 1e-12) is skipped and returns 0; unguarded, a degenerate
    // spring only raises `degenerate` (the grains are then redone guarded,
    // which gives the other grains the same bits).
    M degenerate = {};
    auto spring = [&]<bool kGuarded>(int a, int b, double rest) {
      const V dx = px[b] - px[a], dz = pz[b] - pz[a];
      const V d2 = dx * dx + dz * dz;
      const M live = d2 >= kMinDistance2;
      if constexpr (!kGuarded) degenerate |= ~live & (d2 < kMinDistance2);
      const V d = Sqrt(kGuarded ? (live ? d2 : Splat<V>(1.0)) : d2);
      const V inv = 1.0 / d;
      const V nx = dx * inv, nz = dz * inv;
      const V stretch = d - rest;
      const V vn = (qx[b] - qx[a]) * nx + (qz[b] - qz[a]) * nz;
      V f = law.Evaluate(stretch, vn);
      if constexpr (kGuarded) f = live ? f : zero;
      const V fxs = f * nx, fzs = f * nz;
      ax[a] += fxs;
      az[a] += fzs;
      ax[b] -= fxs;
      az[b] -= fzs;
      if constexpr (kEnergy) {
        const V e = law.Energy(stretch), l = law.Dissipation(f, stretch, vn);
        e_here += kGuarded ? (live ? e : zero) : e;
        l_here += kGuarded ? (live ? l : zero) : l;
      }
      return kGuarded ? (live ? Abs(stretch) : zero) : Abs(stretch);
    };
    auto all_springs = [&]<bool kGuarded>() {
      const V s1 = spring.template operator()<kGuarded>(0, 1, rest_axial);
      const V s2 = spring.template operator()<kGuarded>(0, 2, rest_axial);
      const V s3 = spring.template operator()<kGuarded>(0, 3, rest_axial);
      const V s4 = spring.template operator()<kGuarded>(0, 4, rest_axial);
      const V r1 = spring.template operator()<kGuarded>(1, 2, rest_rim);
      const V r2 = spring.template operator()<kGuarded>(2, 3, rest_rim);
      const V r3 = spring.template operator()<kGuarded>(3, 4, rest_rim);
      const V r4 = spring.template operator()<kGuarded>(4, 1, rest_rim);
      return std::pair{Max(Max(s1, s2), Max(s3, s4)), Max(Max(r1, r2), Max(r3, r4))};
    };
    auto [axial, rim] = all_springs.template operator()<false>();
    if (AnyLane(degenerate)) {  // practically never: start again with the guard
      for (int s = 0; s < 5; ++s) ax[s] = az[s] = zero;
      e_here = l_here = zero;
      std::tie(axial, rim) = all_springs.template operator()<true>();
    }
    // The repeated lanes hold the last grain again: the maxima do not mind.
    max_axial = Max(max_axial, axial);
    max_rim = Max(max_rim, rim);
    for (int k = 0; k < live_lanes; ++k) {
      for (int s = 0; s < 5; ++s) {
        fx[base[k] + s] = ax[s][k];
        fz[base[k] + s] = az[s][k];
      }
      if constexpr (kEnergy) {
        elastic[k % 2] += e_here[k];  // g is even (W is), so k's parity is the grain's
        lost[k % 2] += l_here[k];
      }
    }
  }
  if constexpr (kEnergy) {
    // The two-lane kernel added a zero for the missing odd grain of an odd count.
    if (grain_count % 2 == 1) {
      elastic[1] += 0.0;
      lost[1] += 0.0;
    }
  }
  // Division by a positive constant is monotone, so max(|s|) / l = max(|s| / l).
  const double axial = MaxLane(max_axial), rim = MaxLane(max_rim);
  max_spring_strain = std::max(max_spring_strain, std::max(axial / rest_axial, rim / rest_rim));
  if constexpr (kEnergy) {
    sums.elastic += elastic[0] + elastic[1];
    sums.lost += lost[0] + lost[1];
  }
}

}  // namespace
}  // namespace vibrobed
