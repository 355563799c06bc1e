// The 2-lane kernels, compiled for the baseline instruction set (SSE2 on x86-64).
// Only the kernel templates are expanded here; everything they call is
// inlined (the test core_lane_objects_self_contained checks that this object
// defines no shared inline function another object could take instead).
#include "../kick_drift_kernel.hpp"
#include "bond_kernel.hpp"
#include "lane_kernels.hpp"
#include "pair_kernel.hpp"

namespace vibrobed {

const LaneKernels kLanes2Kernels = VIBROBED_LANE_KERNELS(2);

}  // namespace vibrobed
