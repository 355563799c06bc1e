// The Verlet kick-drift fused with the step's displacement scan
// (rebuild_criterion.hpp), W particles at a time, and the scan alone.
// Compiled once per lane width (forces/kernels_lanes*.cpp) and called through
// the active lane path; rebuild_criterion.cpp's ScanDisplacements (the Gear
// integrator's check) uses the two-lane scan.
//
// Why the bits do not depend on W: the kick-drift is the scalar arithmetic of
// KickDriftAt in every lane; the displacement sums keep the two-lane scan's
// two accumulators (even and odd particles, each in particle order: a W-lane
// vector is added to them two lanes at a time, in order); the maxima (the two
// largest mobile displacements, the vessel's and the lab's) do not depend on
// the order they are taken in (for numbers: a NaN displacement, a blown-up
// state that the next health check ends, can leave another second largest).
// The particles past the last multiple of W are done in pairs as the two-lane
// scan does them, and a last odd one alone.
#pragma once

#include <algorithm>
#include <cstddef>

#include "integrate.hpp"
#include "rebuild_criterion.hpp"
#include "simd.hpp"

namespace vibrobed {
// Internal linkage: each lane TU has its own copy, compiled for its
// instruction set, which no other object can stand in for at link time.
namespace {

// The two largest of a stream, per lane (AddTop2 of simd.hpp in every lane).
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
      AddTop2(a, b, first[k]);
      b = std::max(b, second[k]);
    }
  }
};

// The displacement scan of the new positions: relative to the common shift
// (mobile pairs), to the vessel's displacement (its walls) and, with kLab,
// since the lab-fixed walls' build. Fed W particles at a time (AddLanes),
// then the rest (Rest).
template <int W, bool kLab>
class LaneDisplacementScan {
 public:
  using V = Lanes<W>;
  explicit LaneDisplacementScan(const DisplacementReference& r)
      : xb_(r.x_build), zb_(r.z_build), xl_(r.x_lab), zl_(r.z_lab), cx_(r.shift_x), cz_(r.shift_z),
        dv_(r.vessel_dz) {}

  void AddLanes(std::size_t i, V px, V pz) {
    const V dx = px - LoadLanes<V>(xb_ + i), dz = pz - LoadLanes<V>(zb_ + i);
    const V mx = dx - cx_, mz = dz - cz_, wz = dz - dv_;
    mob_.Add(mx * mx + mz * mz);
    ves_ = Max(ves_, dx * dx + wz * wz);
    for (int k = 0; k < W; k += 2) {
      sx_ += V2{dx[k], dx[k + 1]};
      sz_ += V2{dz[k], dz[k + 1]};
    }
    if constexpr (kLab) {
      const V lx = px - LoadLanes<V>(xl_ + i), lz = pz - LoadLanes<V>(zl_ + i);
      lab_ = Max(lab_, lx * lx + lz * lz);
    }
  }

  // The particles from i to n (fewer than W), already moved: into the maxima
  // one at a time, their sums in pairs as the two-lane scan adds them, then a
  // last odd one; with the lanes reduced, the result.
  DisplacementMaxima Rest(std::size_t i, std::size_t n, const double* __restrict x, const double* __restrict z) {
    DisplacementMaxima d;
    mob_.Finish(d.mobile2, d.mobile2_second);
    d.vessel2 = MaxLane(ves_);
    d.lab2 = MaxLane(lab_);
    for (; i + 2 <= n; i += 2) {
      double dx0, dz0, dx1, dz1;
      AddOne(d, i, x[i], z[i], dx0, dz0);
      AddOne(d, i + 1, x[i + 1], z[i + 1], dx1, dz1);
      sx_ += V2{dx0, dx1};
      sz_ += V2{dz0, dz1};
    }
    d.sum_x = sx_[0] + sx_[1];
    d.sum_z = sz_[0] + sz_[1];
    if (i < n) {
      double dx, dz;
      AddOne(d, i, x[i], z[i], dx, dz);
      d.sum_x += dx;
      d.sum_z += dz;
    }
    return d;
  }

 private:
  // One particle into the maxima of d; its displacement in dx, dz.
  void AddOne(DisplacementMaxima& d, std::size_t i, double x, double z, double& dx, double& dz) const {
    dx = x - xb_[i];
    dz = z - zb_[i];
    const double mx = dx - cx_, mz = dz - cz_, wz = dz - dv_;
    AddTop2(d.mobile2, d.mobile2_second, mx * mx + mz * mz);
    d.vessel2 = std::max(d.vessel2, dx * dx + wz * wz);
    if constexpr (kLab) {
      const double lx = x - xl_[i], lz = z - zl_[i];
      d.lab2 = std::max(d.lab2, lx * lx + lz * lz);
    }
  }

  const double *xb_, *zb_, *xl_, *zl_;
  double cx_, cz_, dv_;
  LaneTop2<W> mob_;
  V ves_ = {}, lab_ = {};
  V2 sx_ = {0.0, 0.0}, sz_ = {0.0, 0.0};  // even and odd particles
};

// The scan of positions already moved.
template <int W, bool kLab>
DisplacementMaxima DisplacementScanKernel(std::size_t n, const double* __restrict x, const double* __restrict z,
                                          const DisplacementReference& ref) {
  using V = Lanes<W>;
  LaneDisplacementScan<W, kLab> scan(ref);
  std::size_t i = 0;
  for (; i + W <= n; i += W) scan.AddLanes(i, LoadLanes<V>(x + i), LoadLanes<V>(z + i));
  return scan.Rest(i, n, x, z);
}

// The kick-drift (KickDriftAt in every lane) and the scan of its new
// positions in one pass.
template <int W, bool kLab>
DisplacementMaxima KickDriftScanKernel(std::size_t n, double dt, double h, double* __restrict x,
                                       double* __restrict z, double* __restrict vx, double* __restrict vz,
                                       double* __restrict vsx, double* __restrict vsz, const double* __restrict fx,
                                       const double* __restrict fz, const DisplacementReference& ref) {
  using V = Lanes<W>;
  LaneDisplacementScan<W, kLab> scan(ref);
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
    scan.AddLanes(i, px, pz);
  }
  for (std::size_t j = i; j < n; ++j) KickDriftAt(j, dt, h, x, z, vx, vz, vsx, vsz, fx, fz);
  return scan.Rest(i, n, x, z);
}

}  // namespace
}  // namespace vibrobed
