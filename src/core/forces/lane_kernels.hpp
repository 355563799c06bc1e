// The kernels of one lane width as a table of entry points: each table is
// built in its own translation unit, compiled for its instruction set
// (kernels_lanes2.cpp, kernels_lanes4.cpp with -mavx2, kernels_lanes8.cpp
// with -mavx512f), and pairs.cpp, bonds.cpp and rebuild_criterion.cpp (the
// fused kick-drift and displacement scan) call the active one.
#pragma once

#include "../rebuild_criterion.hpp"
#include "forces.hpp"

namespace vibrobed {

struct LaneKernels {
  using Pair = void (*)(ParticleArrays&, const PairBatch&, const SpringDashpot&, ForceSums&, double&);
  using Bond = void (*)(ParticleArrays&, int, double, const SpringDashpot&, ForceSums&, double&);
  using KickDriftScan = DisplacementMaxima (*)(std::size_t, double, double, double*, double*, double*, double*,
                                               double*, double*, const double*, const double*,
                                               const DisplacementReference&);
  int width;
  Pair pair[2][2];                   // [kEnergy][kMonitor]
  Bond bond[2];                      // [kEnergy]
  KickDriftScan kick_drift_scan[2];  // [a lab-fixed walls' list is in use]
};

// Fills a table from the kernel templates; only the lane TUs expand it.
#define VIBROBED_LANE_KERNELS(W)                                                                  \
  LaneKernels {                                                                                   \
    W, {{&PairKernel<W, false, false>, &PairKernel<W, false, true>},                              \
        {&PairKernel<W, true, false>, &PairKernel<W, true, true>}},                               \
        {&BondKernel<W, false>, &BondKernel<W, true>},                                            \
        {&KickDriftScanKernel<W, false>, &KickDriftScanKernel<W, true>}                           \
  }

// Defined in kernels_lanes<W>.cpp; the wider ones exist only where the build
// compiled them (VIBROBED_HAVE_LANES4/8).
extern const LaneKernels kLanes2Kernels;
extern const LaneKernels kLanes4Kernels;
extern const LaneKernels kLanes8Kernels;

// The table of ActiveLanePath() (lane_paths.cpp).
const LaneKernels& ActiveLaneKernels();

}  // namespace vibrobed
