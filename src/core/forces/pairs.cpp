// Grain-grain contacts of one pair class: the entry point World calls, on the
// active lane path (the kernel itself is pair_kernel.hpp).
#include "forces.hpp"
#include "lane_kernels.hpp"

namespace vibrobed {

template <bool kEnergy, bool kMonitor>
void PairForces(ParticleArrays& p, const PairList& pairs, int pair_class, double rest, const SpringDashpot& law,
                std::vector<std::int32_t>& contact_scratch, ForceSums& sums, double& class_max_overlap) {
  const std::size_t begin = pairs.ClassBegin(pair_class), end = pairs.ClassEnd(pair_class);
  if (begin == end) return;
  if (contact_scratch.size() < end - begin) contact_scratch.resize(end - begin);
  const PairBatch batch{pairs.i.data() + begin, pairs.j.data() + begin, end - begin, rest, contact_scratch.data()};
  ActiveLaneKernels().pair[kEnergy][kMonitor](p, batch, law, sums, class_max_overlap);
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
