#include "rebuild_criterion.hpp"

#include <algorithm>
#include <cmath>

#include "forces/lane_kernels.hpp"
#include "kick_drift_kernel.hpp"

namespace vibrobed {
DisplacementMaxima ScanDisplacements(std::size_t n, const double* x, const double* z,
                                     const DisplacementReference& ref) {
  return ref.lab ? DisplacementScanKernel<2, true>(n, x, z, ref) : DisplacementScanKernel<2, false>(n, x, z, ref);
}

DisplacementMaxima KickDriftCheck(std::size_t n, double dt, double h, double* x, double* z, double* vx, double* vz,
                                  double* vsx, double* vsz, const double* fx, const double* fz,
                                  const DisplacementReference& ref) {
  return ActiveLaneKernels().kick_drift_scan[ref.lab ? 1 : 0](n, dt, h, x, z, vx, vz, vsx, vsz, fx, fz, ref);
}

int RebuildCriterion(const DisplacementMaxima& d, double skin, bool vessel_walls, bool lab_walls) {
  // A tiny allowance for the round-off of the displacements themselves.
  const double s = skin - 1e-9;
  int rebuild = kRebuildNone;
  if (vessel_walls && std::sqrt(d.vessel2) >= s) rebuild = kRebuildAll;
  if (std::sqrt(d.mobile2) + std::sqrt(d.mobile2_second) >= s) rebuild = kRebuildAll;
  if (lab_walls && std::sqrt(d.lab2) >= s) rebuild |= kRebuildLabWalls;
  return rebuild;
}

}  // namespace vibrobed
