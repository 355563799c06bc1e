// Internal springs of the five-disc grains, two grains per iteration (one in
// each lane; the last one of an odd count in both lanes, lane 0 kept).
#include <algorithm>
#include <numbers>
#include <tuple>
#include <utility>

#include "../simd.hpp"
#include "forces.hpp"

namespace vibrobed {
namespace {
constexpr int kSub = 5;  // sub-particles of a five-disc grain
}

template <bool kEnergy>
void BondForces(ParticleArrays& p, int grain_count, double arm, const SpringDashpot& law, ForceSums& sums,
                double& max_spring_strain) {
  const double rest_axial = arm, rest_rim = std::numbers::sqrt2 * arm;
  double* __restrict fx = p.fx.data();
  double* __restrict fz = p.fz.data();
  const double* __restrict x = p.x.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vsx.data();
  const double* __restrict vz = p.vsz.data();
  V2 max_axial = {0.0, 0.0}, max_rim = {0.0, 0.0}, elastic = {0.0, 0.0}, lost = {0.0, 0.0};
  for (int g = 0; g < grain_count; g += 2) {
    const std::size_t b0 = static_cast<std::size_t>(g) * kSub;
    const bool pair = g + 1 < grain_count;
    const std::size_t b1 = pair ? b0 + kSub : b0;
    V2 px[5], pz[5], qx[5], qz[5], ax[5], az[5];
    V2 e_here = {0.0, 0.0}, l_here = {0.0, 0.0};
    for (int s = 0; s < 5; ++s) {
      px[s] = V2{x[b0 + s], x[b1 + s]};
      pz[s] = V2{z[b0 + s], z[b1 + s]};
      qx[s] = V2{vx[b0 + s], vx[b1 + s]};
      qz[s] = V2{vz[b0 + s], vz[b1 + s]};
      ax[s] = V2{0.0, 0.0};
      az[s] = V2{0.0, 0.0};
    }
    // One spring in both lanes; returns |stretch|. kGuarded: a degenerate
    // spring (d < 1e-12) is skipped and returns 0; unguarded, a degenerate
    // spring only raises `degenerate` (the pair of grains is then redone guarded).
    V2Mask degenerate = {0, 0};
    auto spring = [&]<bool kGuarded>(int a, int b, double rest) {
      const V2 dx = px[b] - px[a], dz = pz[b] - pz[a];
      const V2 d2 = dx * dx + dz * dz;
      const V2Mask live = d2 >= kMinDistance2;
      if constexpr (!kGuarded) degenerate |= ~live & (d2 < kMinDistance2);
      const V2 d = Sqrt(kGuarded ? (live ? d2 : V2{1.0, 1.0}) : d2);
      const V2 inv = 1.0 / d;
      const V2 nx = dx * inv, nz = dz * inv;
      const V2 stretch = d - rest;
      const V2 vn = (qx[b] - qx[a]) * nx + (qz[b] - qz[a]) * nz;
      V2 f = law.Evaluate(stretch, vn);
      if constexpr (kGuarded) f = live ? f : V2{0.0, 0.0};
      const V2 fxs = f * nx, fzs = f * nz;
      ax[a] += fxs;
      az[a] += fzs;
      ax[b] -= fxs;
      az[b] -= fzs;
      if constexpr (kEnergy) {
        const V2 e = law.Energy(stretch), l = law.Dissipation(f, stretch, vn);
        e_here += kGuarded ? (live ? e : V2{0.0, 0.0}) : e;
        l_here += kGuarded ? (live ? l : V2{0.0, 0.0}) : l;
      }
      return kGuarded ? (live ? Abs(stretch) : V2{0.0, 0.0}) : Abs(stretch);
    };
    auto all_springs = [&]<bool kGuarded>() {
      const V2 s1 = spring.template operator()<kGuarded>(0, 1, rest_axial);
      const V2 s2 = spring.template operator()<kGuarded>(0, 2, rest_axial);
      const V2 s3 = spring.template operator()<kGuarded>(0, 3, rest_axial);
      const V2 s4 = spring.template operator()<kGuarded>(0, 4, rest_axial);
      const V2 r1 = spring.template operator()<kGuarded>(1, 2, rest_rim);
      const V2 r2 = spring.template operator()<kGuarded>(2, 3, rest_rim);
      const V2 r3 = spring.template operator()<kGuarded>(3, 4, rest_rim);
      const V2 r4 = spring.template operator()<kGuarded>(4, 1, rest_rim);
      return std::pair{Max(Max(s1, s2), Max(s3, s4)), Max(Max(r1, r2), Max(r3, r4))};
    };
    auto [axial, rim] = all_springs.template operator()<false>();
    if (degenerate[0] | degenerate[1]) {  // practically never: start again with the guard
      for (int s = 0; s < 5; ++s) ax[s] = az[s] = V2{0.0, 0.0};
      e_here = l_here = V2{0.0, 0.0};
      std::tie(axial, rim) = all_springs.template operator()<true>();
    }
    max_axial = Max(max_axial, axial);
    max_rim = Max(max_rim, rim);
    for (int s = 0; s < 5; ++s) {
      fx[b0 + s] = ax[s][0];
      fz[b0 + s] = az[s][0];
    }
    if (pair) {
      for (int s = 0; s < 5; ++s) {
        fx[b1 + s] = ax[s][1];
        fz[b1 + s] = az[s][1];
      }
    } else {
      e_here[1] = 0.0;  // the duplicated lane counts once
      l_here[1] = 0.0;
    }
    if constexpr (kEnergy) {
      elastic += e_here;
      lost += l_here;
    }
  }
  // Division by a positive constant is monotone, so max(|s|) / l = max(|s| / l).
  const double axial = std::max(max_axial[0], max_axial[1]), rim = std::max(max_rim[0], max_rim[1]);
  max_spring_strain = std::max(max_spring_strain, std::max(axial / rest_axial, rim / rest_rim));
  if constexpr (kEnergy) {
    sums.elastic += elastic[0] + elastic[1];
    sums.lost += lost[0] + lost[1];
  }
}

template void BondForces<false>(ParticleArrays&, int, double, const SpringDashpot&, ForceSums&, double&);
template void BondForces<true>(ParticleArrays&, int, double, const SpringDashpot&, ForceSums&, double&);

}  // namespace vibrobed
