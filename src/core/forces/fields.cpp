// Body fields: uniform gravity and the linear drag of the preparation.
#include "forces.hpp"

namespace vibrobed {
namespace {
void AddConstant(std::size_t n, double c, double* __restrict a) {
  for (std::size_t i = 0; i < n; ++i) a[i] += c;
}
}  // namespace

template <bool kEnergy>
double GravityForces(ParticleArrays& p, double weight) {
  const std::size_t n = p.size();
  AddConstant(n, -weight, p.fz.data());
  double energy = 0.0;
  if constexpr (kEnergy) {
    const double* __restrict z = p.z.data();
    for (std::size_t i = 0; i < n; ++i) energy += weight * z[i];
  }
  return energy;
}

template <bool kEnergy>
void DragForces(ParticleArrays& p, double drag, ForceSums& sums) {
  const std::size_t n = p.size();
  double* __restrict fx = p.fx.data();
  double* __restrict fz = p.fz.data();
  const double* __restrict vx = p.vsx.data();
  const double* __restrict vz = p.vsz.data();
  for (std::size_t i = 0; i < n; ++i) {
    fx[i] -= drag * vx[i];
    fz[i] -= drag * vz[i];
    if constexpr (kEnergy) sums.lost += drag * (vx[i] * vx[i] + vz[i] * vz[i]);
  }
}

template double GravityForces<false>(ParticleArrays&, double);
template double GravityForces<true>(ParticleArrays&, double);
template void DragForces<false>(ParticleArrays&, double, ForceSums&);
template void DragForces<true>(ParticleArrays&, double, ForceSums&);

}  // namespace vibrobed
