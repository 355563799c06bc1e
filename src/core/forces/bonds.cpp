// Internal springs of the five-disc grains: the entry point World calls, on
// the active lane path (the kernel itself is bond_kernel.hpp).
#include "forces.hpp"
#include "lane_kernels.hpp"

namespace vibrobed {

template <bool kEnergy>
void BondForces(ParticleArrays& p, int grain_count, double arm, const SpringDashpot& law, ForceSums& sums,
                double& max_spring_strain) {
  ActiveLaneKernels().bond[kEnergy](p, grain_count, arm, law, sums, max_spring_strain);
}

template void BondForces<false>(ParticleArrays&, int, double, const SpringDashpot&, ForceSums&, double&);
template void BondForces<true>(ParticleArrays&, int, double, const SpringDashpot&, ForceSums&, double&);

}  // namespace vibrobed
