// The Verlet kick-drift fused with the step's displacement scan
// (rebuild_criterion.hpp), W particles at a time. Compiled once per lane
// width (forces/kernels_lanes*.cpp) and called through the active lane path.
//
// Why the bits do not depend on W: the kick-drift is the scalar arithmetic of
// KickDriftAt in every lane; the displacement sums keep the two-lane scan's
// two accumulators (even and odd particles, each in particle order: a W-lane
// vector is added to them two lanes at a time, in order); the maxima (the two
// largest mobile displacements, the vessel's and the lab's) do not depend on
// the order they are taken in (for numbers: a NaN displacement, a blown-up
// state that the next health check ends, can leave another second largest).
// The particles past the last multiple of W
// are done in pairs as the two-lane scan does them, and a last odd one alone.
#pragma once

#include <algorithm>
#include <cstddef>

#include "rebuild_criterion.hpp"
#include "simd.hpp"

namespace vibrobed {
// Internal linkage: each lane TU has its own copy, compiled for its
// instruction set, which no other object can stand in for at link time.
namespace {

// The two largest of a stream, per lane (simd.hpp's Top2 for W lanes).
template <int W>
struct LaneTop2 {
  Lanes<W> first = {}, second = {};
  void Add(Lanes<W> v) {
    second = Max(second, Min(first, v));
    first = Max(first, v);
  }
  // The two largest over the lanes: the two largest of the lanes' firsts and seconds.
  void Finish(double& a, double& b) const {
    a = first[0];
    b = second[0];
    for (int k = 1; k < W; ++k) {
      b = std::max(std::max(b, second[k]), std::min(a, first[k]));
      a = std::max(a, first[k]);
    }
  }
};

// One particle's kick-drift (KickDriftAt) and its displacements: into the
// scalar maxima of d, and its dx, dz returned for the pair sums.
template <bool kLab>
inline void KickDriftOne(std::size_t i, double dt, double h, double* __restrict x, double* __restrict z,
                         double* __restrict vx, double* __restrict vz, double* __restrict vsx,
                         double* __restrict vsz, const double* __restrict fx, const double* __restrict fz,
                         const DisplacementReference& ref, DisplacementMaxima& d, double& dx, double& dz) {
  const double ax = h * fx[i], az = h * fz[i];
  const double ux = vx[i] + ax, uz = vz[i] + az;
  vx[i] = ux;
  vz[i] = uz;
  const double px = x[i] + dt * ux, pz = z[i] + dt * uz;
  x[i] = px;
  z[i] = pz;
  vsx[i] = ux + ax;
  vsz[i] = uz + az;
  dx = px - ref.x_build[i];
  dz = pz - ref.z_build[i];
  const double mx = dx - ref.shift_x, mz = dz - ref.shift_z, wz = dz - ref.vessel_dz;
  AddTop2(d.mobile2, d.mobile2_second, mx * mx + mz * mz);
  d.vessel2 = std::max(d.vessel2, dx * dx + wz * wz);
  if constexpr (kLab) {
    const double lx = px - ref.x_lab[i], lz = pz - ref.z_lab[i];
    d.lab2 = std::max(d.lab2, lx * lx + lz * lz);
  }
}

template <int W, bool kLab>
DisplacementMaxima KickDriftScanKernel(std::size_t n, double dt, double h, double* __restrict x,
                                       double* __restrict z, double* __restrict vx, double* __restrict vz,
                                       double* __restrict vsx, double* __restrict vsz, const double* __restrict fx,
                                       const double* __restrict fz, const DisplacementReference& ref) {
  using V = Lanes<W>;
  const double* __restrict xb = ref.x_build;
  const double* __restrict zb = ref.z_build;
  const double* __restrict xl = ref.x_lab;
  const double* __restrict zl = ref.z_lab;
  const double cx = ref.shift_x, cz = ref.shift_z, dv = ref.vessel_dz;
  LaneTop2<W> mob;
  V ves = {}, lab = {};
  V2 sx = {0.0, 0.0}, sz = {0.0, 0.0};  // even and odd particles
  std::size_t i = 0;
  for (; i + W <= n; i += W) {
    const V ax = h * LoadLanes<V>(fx + i), az = h * LoadLanes<V>(fz + i);
    const V ux = LoadLanes<V>(vx + i) + ax, uz = LoadLanes<V>(vz + i) + az;
    StoreLanes(vx + i, ux);
    StoreLanes(vz + i, uz);
    const V px = LoadLanes<V>(x + i) + dt * ux, pz = LoadLanes<V>(z + i) + dt * uz;
    StoreLanes(x + i, px);
    StoreLanes(z + i, pz);
    StoreLanes(vsx + i, ux + ax);
    StoreLanes(vsz + i, uz + az);
    const V dx = px - LoadLanes<V>(xb + i), dz = pz - LoadLanes<V>(zb + i);
    const V mx = dx - cx, mz = dz - cz, wz = dz - dv;
    mob.Add(mx * mx + mz * mz);
    ves = Max(ves, dx * dx + wz * wz);
    for (int k = 0; k < W; k += 2) {
      sx += V2{dx[k], dx[k + 1]};
      sz += V2{dz[k], dz[k + 1]};
    }
    if constexpr (kLab) {
      const V lx = px - LoadLanes<V>(xl + i), lz = pz - LoadLanes<V>(zl + i);
      lab = Max(lab, lx * lx + lz * lz);
    }
  }
  DisplacementMaxima d;
  mob.Finish(d.mobile2, d.mobile2_second);
  d.vessel2 = MaxLane(ves);
  d.lab2 = MaxLane(lab);
  for (; i + 2 <= n; i += 2) {
    double dx0, dz0, dx1, dz1;
    KickDriftOne<kLab>(i, dt, h, x, z, vx, vz, vsx, vsz, fx, fz, ref, d, dx0, dz0);
    KickDriftOne<kLab>(i + 1, dt, h, x, z, vx, vz, vsx, vsz, fx, fz, ref, d, dx1, dz1);
    sx += V2{dx0, dx1};
    sz += V2{dz0, dz1};
  }
  d.sum_x = sx[0] + sx[1];
  d.sum_z = sz[0] + sz[1];
  if (i < n) {
    double dx, dz;
    KickDriftOne<kLab>(i, dt, h, x, z, vx, vz, vsx, vsz, fx, fz, ref, d, dx, dz);
    d.sum_x += dx;
    d.sum_z += dz;
  }
  return d;
}

}  // namespace
}  // namespace vibrobed
