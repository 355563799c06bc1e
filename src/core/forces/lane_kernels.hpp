// The force kernels of one lane width as a table of entry points: each table
// is built in its own translation unit, compiled for its instruction set
// (kernels_lanes2.cpp, kernels_lanes4.cpp with -mavx2, kernels_lanes8.cpp
// with -mavx512f), and pairs.cpp and bonds.cpp call the active one.
#pragma once

#include "forces.hpp"

namespace vibrobed {

struct LaneKernels {
  using Pair = void (*)(ParticleArrays&, const PairBatch&, const SpringDashpot&, ForceSums&, double&);
  using Bond = void (*)(ParticleArrays&, int, double, const SpringDashpot&, ForceSums&, double&);
  int width;
  Pair pair[2][2];  // [kEnergy][kMonitor]
  Bond bond[2];     // [kEnergy]
};

// Fills a table from the kernel templates; only the lane TUs expand it.
#define VIBROBED_LANE_KERNELS(W)                                                                  \
  LaneKernels {                                                                                   \
    W, {{&PairKernel<W, false, false>, &PairKernel<W, false, true>},                              \
        {&PairKernel<W, true, false>, &PairKernel<W, true, true>}},                               \
        {&BondKernel<W, false>, &BondKernel<W, true>}                                             \
  }

// Defined in kernels_lanes<W>.cpp; the wider ones exist only where the build
// compiled them (VIBROBED_HAVE_LANES4/8).
extern const LaneKernels kLanes2Kernels;
extern const LaneKernels kLanes4Kernels;
extern const LaneKernels kLanes8Kernels;

// The table of ActiveLanePath() (lane_paths.cpp).
const LaneKernels& ActiveLaneKernels();

}  // namespace vibrobed
