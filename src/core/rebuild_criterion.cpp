#include "rebuild_criterion.hpp"

#include <algorithm>
#include <cmath>

#include "forces/lane_kernels.hpp"
#include "simd.hpp"

namespace vibrobed {
namespace {

// Relative to the common shift (cx, cz) (mobile pairs), relative to the
// vessel's displacement dv (its walls), and, with kLab, since the lab-fixed
// walls' build in the lab frame. Fed two particles at a time (AddPair);
// Pairs() reduces the lanes, and a last odd particle is added to that result (AddOne).
template <bool kLab>
class DisplacementScan {
 public:
  explicit DisplacementScan(const DisplacementReference& r)
      : xb_(r.x_build), zb_(r.z_build), xl_(r.x_lab), zl_(r.z_lab), cx_(r.shift_x), cz_(r.shift_z),
        dv_(r.vessel_dz) {}

  void AddPair(std::size_t i, V2 px, V2 pz) {
    const V2 dx = px - Load(xb_ + i), dz = pz - Load(zb_ + i);
    const V2 ux = dx - cx_, uz = dz - cz_, wz = dz - dv_;
    mob_.Add(ux * ux + uz * uz);
    ves_ = Max(ves_, dx * dx + wz * wz);
    sx_ += dx;
    sz_ += dz;
    if constexpr (kLab) {
      const V2 lx = px - Load(xl_ + i), lz = pz - Load(zl_ + i);
      lab_ = Max(lab_, lx * lx + lz * lz);
    }
  }
  DisplacementMaxima Pairs() const {
    DisplacementMaxima d;
    mob_.Finish(d.mobile2, d.mobile2_second);
    d.vessel2 = std::max(ves_[0], ves_[1]);
    d.lab2 = std::max(lab_[0], lab_[1]);
    d.sum_x = sx_[0] + sx_[1];
    d.sum_z = sz_[0] + sz_[1];
    return d;
  }
  void AddOne(DisplacementMaxima& d, std::size_t i, double x, double z) const {
    const double dx = x - xb_[i], dz = z - zb_[i];
    const double ux = dx - cx_, uz = dz - cz_, wz = dz - dv_;
    AddTop2(d.mobile2, d.mobile2_second, ux * ux + uz * uz);
    d.vessel2 = std::max(d.vessel2, dx * dx + wz * wz);
    d.sum_x += dx;
    d.sum_z += dz;
    if constexpr (kLab) {
      const double lx = x - xl_[i], lz = z - zl_[i];
      d.lab2 = std::max(d.lab2, lx * lx + lz * lz);
    }
  }

 private:
  const double *xb_, *zb_, *xl_, *zl_;
  double cx_, cz_, dv_;
  Top2 mob_;
  V2 ves_ = {0.0, 0.0}, lab_ = {0.0, 0.0}, sx_ = {0.0, 0.0}, sz_ = {0.0, 0.0};
};

template <bool kLab>
DisplacementMaxima Scan(std::size_t n, const double* __restrict x, const double* __restrict z,
                        const DisplacementReference& ref) {
  DisplacementScan<kLab> scan(ref);
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) scan.AddPair(i, Load(x + i), Load(z + i));
  DisplacementMaxima d = scan.Pairs();
  if (i < n) scan.AddOne(d, i, x[i], z[i]);
  return d;
}

}  // namespace

DisplacementMaxima ScanDisplacements(std::size_t n, const double* x, const double* z,
                                     const DisplacementReference& ref) {
  return ref.lab ? Scan<true>(n, x, z, ref) : Scan<false>(n, x, z, ref);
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
