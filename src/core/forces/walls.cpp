// Grain-wall forces: disc walls moving with their bodies, flat walls, the
// soft plate and the side backstops (containment).
#include <algorithm>
#include <cmath>

#include "forces.hpp"

namespace vibrobed {

// The same law as the grain-grain contacts, with the wall disc's prescribed velocity.
template <bool kEnergy, bool kMonitor>
void WallDiscForces(ParticleArrays& p, const WallDiscs& walls, const PairList& wall_pairs,
                    const std::array<double, 2>& wall_rest, BodyState bodies, const SpringDashpot& law,
                    ForceSums& sums, ForceMonitors& monitors) {
  const double* __restrict x = p.x.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vsx.data();
  const double* __restrict vz = p.vsz.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fz = p.fz.data();
  for (int cls = 0; cls < 2; ++cls) {
    const double rest = wall_rest[cls], rest2 = rest * rest;
    double max_overlap = 0.0;
    for (std::size_t q = wall_pairs.ClassBegin(cls); q < wall_pairs.ClassEnd(cls); ++q) {
      const int i = wall_pairs.i[q], w = wall_pairs.j[q];
      const int body = walls.body[w];
      const double wvz = bodies.vz[body];
      const double dx = walls.x[w] - x[i], dz = walls.z[w] + bodies.z[body] - z[i];
      const double d2 = dx * dx + dz * dz;
      if (d2 >= rest2 || d2 < kMinDistance2) continue;
      const double d = std::sqrt(d2);
      const double nx = dx / d, nz = dz / d;
      const double stretch = d - rest;
      const double vn = (0.0 - vx[i]) * nx + (wvz - vz[i]) * nz;
      const double f = law.Evaluate(stretch, vn);
      fx[i] += f * nx;
      fz[i] += f * nz;
      sums.wall_fz += f * nz;
      if constexpr (kEnergy) {
        sums.elastic += law.Energy(stretch);
        sums.lost += law.Dissipation(f, stretch, vn);
        sums.gained += f * nz * wvz;
      }
      if constexpr (kMonitor) max_overlap = std::max(max_overlap, -stretch);
    }
    if constexpr (kMonitor) {
      double& mo = monitors.max_overlap[kCentreWall + cls];
      mo = std::max(mo, max_overlap);
    }
  }
}

// The pair law against the closest wall point, rest length = the disc radius.
template <bool kEnergy, bool kMonitor>
void FlatWallForces(ParticleArrays& p, double width, double vessel_z, double vessel_vz, const SpringDashpot& law,
                    ForceSums& sums, ForceMonitors& monitors) {
  const std::size_t n = p.size();
  double* __restrict fx = p.fx.data();
  double* __restrict fz = p.fz.data();
  const double* __restrict x = p.x.data();
  const double* __restrict z = p.z.data();
  const double* __restrict vx = p.vsx.data();
  const double* __restrict vz = p.vsz.data();
  const double* __restrict radius = p.radius.data();
  double& elastic = sums.elastic;
  double& lost = sums.lost;
  double& gained = sums.gained;
  double& wall_fz = sums.wall_fz;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = radius[i];
    const double floor_gap = z[i] - vessel_z;
    if (floor_gap < r) {
      const double vn = vz[i] - vessel_vz;  // n = (0, -1)
      const double f = law.Evaluate(floor_gap - r, vn);
      fz[i] -= f;
      wall_fz -= f;
      if constexpr (kEnergy) {
        elastic += law.Energy(floor_gap - r);
        lost += law.Dissipation(f, floor_gap - r, vn);
        gained += -f * vessel_vz;
      }
      if constexpr (kMonitor) {
        monitors.max_overlap[kCentreWall] = std::max(monitors.max_overlap[kCentreWall], r - floor_gap);
      }
    }
    const double left_gap = x[i];
    if (left_gap < r) {
      const double vn = vx[i];  // n = (-1, 0)
      const double f = law.Evaluate(left_gap - r, vn);
      fx[i] -= f;
      if constexpr (kEnergy) {
        elastic += law.Energy(left_gap - r);
        lost += law.Dissipation(f, left_gap - r, vn);
      }
    }
    const double right_gap = width - x[i];
    if (right_gap < r) {
      const double vn = -vx[i];  // n = (+1, 0)
      const double f = law.Evaluate(right_gap - r, vn);
      fx[i] += f;
      if constexpr (kEnergy) {
        elastic += law.Energy(right_gap - r);
        lost += law.Dissipation(f, right_gap - r, vn);
      }
    }
  }
}

template <bool kEnergy, bool kMonitor>
void PlateForces(ParticleArrays& p, double kp, double vessel_z, double vessel_vz, ForceSums& sums,
                 ForceMonitors& monitors) {
  const std::size_t n = p.size();
  double* __restrict fz = p.fz.data();
  const double* __restrict z = p.z.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double depth = vessel_z - z[i];
    if (depth <= 0.0) continue;
    const double f = kp * depth;
    fz[i] += f;
    sums.wall_fz += f;
    if constexpr (kEnergy) {
      sums.elastic += 0.5 * kp * depth * depth;
      sums.gained += f * vessel_vz;
    }
    if constexpr (kMonitor) {
      monitors.max_overlap[kPlate] = std::max(monitors.max_overlap[kPlate], depth);
    }
  }
}

template <bool kEnergy>
void ContainmentForces(ParticleArrays& p, double kc, double width, ForceSums& sums, ForceMonitors& monitors) {
  const std::size_t n = p.size();
  double* __restrict fx = p.fx.data();
  const double* __restrict x = p.x.data();
  long activations = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double depth = 0.0;
    if (x[i] < 0.0) {
      depth = -x[i];
      fx[i] += kc * depth;
    } else if (x[i] > width) {
      depth = x[i] - width;
      fx[i] -= kc * depth;
    } else {
      continue;
    }
    ++activations;
    if constexpr (kEnergy) sums.elastic += 0.5 * kc * depth * depth;
  }
  monitors.containment_activations += activations;
}

#define VIBROBED_WALL_FORCES(E, M)                                                                            \
  template void WallDiscForces<E, M>(ParticleArrays&, const WallDiscs&, const PairList&,                     \
                                     const std::array<double, 2>&, BodyState, const SpringDashpot&, ForceSums&, \
                                     ForceMonitors&);                                                          \
  template void FlatWallForces<E, M>(ParticleArrays&, double, double, double, const SpringDashpot&, ForceSums&, \
                                     ForceMonitors&);                                                          \
  template void PlateForces<E, M>(ParticleArrays&, double, double, double, ForceSums&, ForceMonitors&);
VIBROBED_WALL_FORCES(false, false)
VIBROBED_WALL_FORCES(false, true)
VIBROBED_WALL_FORCES(true, false)
VIBROBED_WALL_FORCES(true, true)
#undef VIBROBED_WALL_FORCES
template void ContainmentForces<false>(ParticleArrays&, double, double, ForceSums&, ForceMonitors&);
template void ContainmentForces<true>(ParticleArrays&, double, double, ForceSums&, ForceMonitors&);

}  // namespace vibrobed
