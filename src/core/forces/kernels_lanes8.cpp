// The 8-lane kernels, compiled for AVX-512F (-mavx512f, set in src/core/CMakeLists.txt).
// Only the kernel templates are expanded here; everything they call is
// inlined (the test core_lane_objects_self_contained checks that this object
// defines no shared inline function another object could take instead).
#include "../kick_drift_kernel.hpp"
#include "bond_kernel.hpp"
#include "lane_kernels.hpp"
#include "pair_kernel.hpp"

namespace vibrobed {

const LaneKernels kLanes8Kernels = VIBROBED_LANE_KERNELS(8);

}  // namespace vibrobed
