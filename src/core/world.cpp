#include "vibrobed/core/world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <tuple>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "vibrobed/core/scene_checks.hpp"

namespace vibrobed {
namespace {
constexpr int kPoeschelSubParticles = 5;
constexpr long kHealthInterval = 50;     // steps between blow-up checks
constexpr double kMinDistance2 = 1e-24;  // SPEC: pairs closer than 1e-12 are skipped

inline int ClassOfMobilePair(std::uint8_t a, std::uint8_t b) { return a + b; }  // 0 cc, 1 cr, 2 rr

// Two lanes of doubles (GCC/Clang vector extension; SSE2 on x86-64, so the
// portable build has them). The force loops evaluate two contacts (or two
// grains' springs) at once, one per lane: their square roots and divisions
// share one unit, on which a two-lane operation costs about what a scalar one
// does. Each lane does exactly the scalar arithmetic in the same order, so the
// results do not depend on the vector width (with -ffp-contract=off a
// -march=native build gives the same bits as the portable one).
typedef double V2 __attribute__((vector_size(16)));
typedef long long V2Mask __attribute__((vector_size(16)));
inline V2 Sqrt(V2 v) {
#if defined(__SSE2__)
  return reinterpret_cast<V2>(_mm_sqrt_pd(reinterpret_cast<__m128d>(v)));
#else
  return V2{std::sqrt(v[0]), std::sqrt(v[1])};
#endif
}
inline V2 Abs(V2 v) { return reinterpret_cast<V2>(reinterpret_cast<V2Mask>(v) & 0x7fffffffffffffffLL); }
// min(m, v) per lane; a NaN v leaves m.
inline V2 Min(V2 m, V2 v) {
#if defined(__SSE2__)
  return reinterpret_cast<V2>(_mm_min_pd(reinterpret_cast<__m128d>(v), reinterpret_cast<__m128d>(m)));
#else
  return v < m ? v : m;
#endif
}
// max(m, v) per lane with std::max's rule: a NaN v leaves m.
inline V2 Max(V2 m, V2 v) {
#if defined(__SSE2__)
  return reinterpret_cast<V2>(_mm_max_pd(reinterpret_cast<__m128d>(v), reinterpret_cast<__m128d>(m)));
#else
  return m < v ? v : m;
#endif
}

// Streaming kernels take their arrays as __restrict parameters: GCC honours
// restrict on parameters (not on local pointers) and then vectorises them.

// v += h f; x += dt v; v* = v + h f, for particle i.
inline void KickDriftAt(std::size_t i, double dt, double h, double* __restrict x, double* __restrict z,
                        double* __restrict vx, double* __restrict vz, double* __restrict vsx, double* __restrict vsz,
                        const double* __restrict fx, const double* __restrict fz) {
  const double ax = h * fx[i], az = h * fz[i];
  const double ux = vx[i] + ax, uz = vz[i] + az;
  vx[i] = ux;
  vz[i] = uz;
  x[i] += dt * ux;
  z[i] += dt * uz;
  vsx[i] = ux + ax;
  vsz[i] = uz + az;
}
void KickDrift(std::size_t n, double dt, double h, double* __restrict x, double* __restrict z, double* __restrict vx,
               double* __restrict vz, double* __restrict vsx, double* __restrict vsz, const double* __restrict fx,
               const double* __restrict fz) {
  for (std::size_t i = 0; i < n; ++i) KickDriftAt(i, dt, h, x, z, vx, vz, vsx, vsz, fx, fz);
}

void Kick(std::size_t n, double h, double* __restrict vx, double* __restrict vz, const double* __restrict fx,
          const double* __restrict fz) {
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += h * fx[i];
    vz[i] += h * fz[i];
  }
}

void AddConstant(std::size_t n, double c, double* __restrict a) {
  for (std::size_t i = 0; i < n; ++i) a[i] += c;
}

inline V2 Load(const double* p) {
  V2 v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline void Store(double* p, V2 v) { __builtin_memcpy(p, &v, sizeof v); }

// The two largest of a stream, per lane: first' = max(first, v), second' =
// max(second, min(first, v)); and of two lanes or a scalar at the end.
struct Top2 {
  V2 first = {0.0, 0.0}, second = {0.0, 0.0};
  void Add(V2 v) {
    second = Max(second, Min(first, v));
    first = Max(first, v);
  }
  void Finish(double& a, double& b) const {
    a = std::max(first[0], first[1]);
    b = std::max(std::min(first[0], first[1]), std::max(second[0], second[1]));
  }
};
inline void AddTop2(double& first, double& second, double v) {
  second = std::max(second, std::min(first, v));
  first = std::max(first, v);
}

// Largest squared displacements since the builds: relative to the common
// shift (cx, cz) (mobile pairs), relative to the vessel's displacement dv (its
// walls), and, with kLab, since the lab-fixed walls' build in the lab frame;
// also the summed displacement (for the next shift). Fed two particles at a
// time (AddPair); Pairs() reduces the lanes, and a last odd particle is added
// to that result (AddOne).
template <bool kLab>
class DisplacementScan {
 public:
  DisplacementScan(const double* xb, const double* zb, const double* xl, const double* zl, double cx, double cz,
                   double dv)
      : xb_(xb), zb_(zb), xl_(xl), zl_(zl), cx_(cx), cz_(cz), dv_(dv) {}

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
DisplacementMaxima MaxDisplacements(std::size_t n, const double* __restrict x, const double* __restrict z,
                                    const double* __restrict xb, const double* __restrict zb,
                                    const double* __restrict xl, const double* __restrict zl, double cx, double cz,
                                    double dv) {
  DisplacementScan<kLab> scan(xb, zb, xl, zl, cx, cz, dv);
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) scan.AddPair(i, Load(x + i), Load(z + i));
  DisplacementMaxima d = scan.Pairs();
  if (i < n) scan.AddOne(d, i, x[i], z[i]);
  return d;
}

// KickDrift fused with MaxDisplacements: the displacement check of the step
// reads the new positions while they are in registers. Same arithmetic as the two.
template <bool kLab>
DisplacementMaxima KickDriftCheck(std::size_t n, double dt, double h, double* __restrict x, double* __restrict z,
                                  double* __restrict vx, double* __restrict vz, double* __restrict vsx,
                                  double* __restrict vsz, const double* __restrict fx, const double* __restrict fz,
                                  const double* __restrict xb, const double* __restrict zb, const double* __restrict xl,
                                  const double* __restrict zl, double cx, double cz, double dv) {
  DisplacementScan<kLab> scan(xb, zb, xl, zl, cx, cz, dv);
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    const V2 ax = h * Load(fx + i), az = h * Load(fz + i);
    const V2 ux = Load(vx + i) + ax, uz = Load(vz + i) + az;
    Store(vx + i, ux);
    Store(vz + i, uz);
    const V2 px = Load(x + i) + dt * ux, pz = Load(z + i) + dt * uz;
    Store(x + i, px);
    Store(z + i, pz);
    Store(vsx + i, ux + ax);
    Store(vsz + i, uz + az);
    scan.AddPair(i, px, pz);
  }
  DisplacementMaxima d = scan.Pairs();
  if (i < n) {
    KickDriftAt(i, dt, h, x, z, vx, vz, vsx, vsz, fx, fz);
    scan.AddOne(d, i, x[i], z[i]);
  }
  return d;
}
}  // namespace

World::World(const SceneDef& scene) : scene_(scene) {
  grain_count_ = scene.grains.count;
  per_grain_ = scene.grains.shape == GrainShape::kPoeschel ? kPoeschelSubParticles : 1;
  dt_ = ActualDt(scene);
  inv_mass_ = 1.0 / scene.grains.sub_mass;
  const double damping = scene.internal_damping ? scene.contact.gamma : 0.0;
  bond_law_ = SpringDashpot{scene.contact.k, damping, false};
  contact_law_ = SpringDashpot{scene.contact.k, scene.contact.gamma, scene.contact.clip_tensile};

  const std::size_t n = static_cast<std::size_t>(grain_count_) * per_grain_;
  p_.Resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool centre = (i % per_grain_) == 0;
    p_.grain[i] = static_cast<std::int32_t>(i / per_grain_);
    p_.kind[i] = static_cast<std::uint8_t>(centre ? SubKind::kCentre : SubKind::kRing);
    if (scene.grains.shape == GrainShape::kDisc) {
      p_.radius[i] = scene.grains.disc_radius;
    } else {
      p_.radius[i] = centre ? scene.grains.centre_radius : scene.grains.ring_radius;
    }
  }
  kind_radius_ = {scene.grains.shape == GrainShape::kDisc ? scene.grains.disc_radius : scene.grains.centre_radius,
                  scene.grains.ring_radius};
  pair_rest_ = {kind_radius_[0] + kind_radius_[0], kind_radius_[0] + kind_radius_[1],
                kind_radius_[1] + kind_radius_[1]};
  wall_rest_ = {kind_radius_[0] + scene.vessel.wall_radius, kind_radius_[1] + scene.vessel.wall_radius};
  if (scene.run.integrator == Integrator::kGear) gear_.Resize(n);
  BuildBonds();
  BuildWalls();
  UpdateBodies();
}

void World::BuildBonds() {
  if (scene_.grains.shape != GrainShape::kPoeschel) return;
  const double arm = scene_.grains.centre_radius + scene_.grains.ring_radius;
  for (int g = 0; g < grain_count_; ++g) {
    const int base = g * kPoeschelSubParticles;
    for (int s = 1; s <= 4; ++s) {
      bonds_.i.push_back(base);
      bonds_.j.push_back(base + s);
      bonds_.rest.push_back(arm);
    }
    for (int s = 1; s <= 4; ++s) {
      bonds_.i.push_back(base + s);
      bonds_.j.push_back(base + (s % 4) + 1);
      bonds_.rest.push_back(std::numbers::sqrt2 * arm);
    }
  }
}

void World::BuildWalls() {
  body_moves_ = {true, true, false};
  if (scene_.vessel.walls != WallKind::kDiscs) return;
  const auto& v = scene_.vessel;
  auto add = [this](double x, double z, Body body) {
    walls_.x.push_back(x);
    walls_.z.push_back(z);
    walls_.body.push_back(static_cast<std::uint8_t>(body));
  };
  const int bottom = static_cast<int>(std::lround(v.width / v.spacing));
  for (int k = 0; k <= bottom; ++k) add(k * v.spacing, 0.0, kVesselBody);
  const int side = static_cast<int>(std::lround(v.height / v.spacing));
  for (int k = 1; k <= side; ++k) {
    add(0.0, k * v.spacing, kVesselBody);
    add(v.width, k * v.spacing, kVesselBody);
  }
  const int extension = static_cast<int>(std::floor(scene_.init.fill_height / v.spacing));
  for (int k = side + 1; k <= extension; ++k) {
    add(0.0, k * v.spacing, kExtensionBody);
    add(v.width, k * v.spacing, kExtensionBody);
  }
  if (scene_.tube.enabled && scene_.tube.columns) {  // columns = false: the no-tube control
    const int count = static_cast<int>(std::lround(scene_.tube.hc / v.spacing));
    for (double side_x : {v.width / 2 - scene_.tube.dc / 2, v.width / 2 + scene_.tube.dc / 2}) {
      for (int k = 0; k <= count; ++k) add(side_x, scene_.tube.hs + k * v.spacing, kTubeBody);
    }
  }
  body_active_ = {true, false, scene_.tube.enabled && scene_.tube.columns};
  vessel_wall_discs_ = true;
}

void World::PlaceGrain(int grain, double cx, double cz, double theta, double vx, double vz) {
  const std::size_t base = static_cast<std::size_t>(grain) * per_grain_;
  const double arm = scene_.grains.centre_radius + scene_.grains.ring_radius;
  for (int s = 0; s < per_grain_; ++s) {
    const std::size_t i = base + s;
    double x = cx, z = cz;
    if (s > 0) {
      const double a = theta + (s - 1) * std::numbers::pi / 2;
      x += arm * std::cos(a);
      z += arm * std::sin(a);
    }
    p_.x[i] = x;
    p_.z[i] = z;
    p_.vx[i] = vx;
    p_.vz[i] = vz;
  }
  rebuild_needed_ = true;
}

void World::SetVesselMotion(const VesselMotion& motion) {
  motion_ = motion;
  UpdateBodies();
}

void World::SetTime(double t) {
  time_ = t;
  UpdateBodies();
}

void World::SetBodyActive(Body body, bool active) {
  body_active_[body] =
      active && std::any_of(walls_.body.begin(), walls_.body.end(), [body](std::uint8_t b) { return b == body; });
  rebuild_needed_ = true;
}

void World::UpdateBodies() {
  const double z = motion_.Position(time_);
  const double vz = motion_.Velocity(time_);
  for (int b = 0; b < kBodyCount; ++b) {
    body_z_[b] = body_moves_[b] ? z : 0.0;
    body_vz_[b] = body_moves_[b] ? vz : 0.0;
  }
}

void World::Refresh() {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    p_.vsx[i] = p_.vx[i];
    p_.vsz[i] = p_.vz[i];
  }
  UpdateBodies();
  RebuildNeighbours();
  have_power_ = false;
  PhaseTimer timer(profile_);
  ComputeForces(timer);
  if (scene_.run.integrator == Integrator::kGear) {
    const double h = 0.5 * dt_ * dt_ * inv_mass_;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      gear_.r2x[i] = h * p_.fx[i];
      gear_.r2z[i] = h * p_.fz[i];
      gear_.r3x[i] = gear_.r3z[i] = gear_.r4x[i] = gear_.r4z[i] = 0.0;
    }
  }
}

void World::Step() {
  if (failure_) return;
  PhaseTimer timer(profile_);
  const bool gear = scene_.run.integrator == Integrator::kGear;
  if (gear) {
    GearPredict();
  } else {
    VerletFirstHalf();
  }
  time_ += dt_;
  ++step_;
  UpdateBodies();
  timer.Lap(Phase::kIntegrate);

  if (rebuild_needed_) {
    RebuildNeighbours(true);
  } else {
    const int rebuild = NeedRebuild();
    if (rebuild & kRebuildAll) RebuildNeighbours(false);
    if (rebuild & kRebuildLabWalls) RebuildLabWalls();
  }
  timer.Lap(Phase::kNeighbours);

  ComputeForces(timer);

  if (gear) {
    GearCorrect();
  } else {
    VerletSecondHalf();
  }
  timer.Lap(Phase::kIntegrate);

  if (step_ % kHealthInterval == 0) {
    if (auto f = CheckHealth()) failure_ = f;
    timer.Lap(Phase::kChecks);
  }
  ++profile_.steps;
}

// Kick-drift with f(t); the dashpots then see v* = v(t + dt/2) + dt/2 a(t).
// Unless the lists are to be rebuilt anyway, the step's displacement check
// (NeedRebuild) is done in the same pass.
void World::VerletFirstHalf() {
  const std::size_t n = p_.size();
  const double h = 0.5 * dt_ * inv_mass_;
  displacements_fresh_ = false;
  if (rebuild_needed_ || scene_.neighbour.method != NeighbourMethod::kVerletList || x_at_build_.size() != n) {
    KickDrift(n, dt_, h, p_.x.data(), p_.z.data(), p_.vx.data(), p_.vz.data(), p_.vsx.data(), p_.vsz.data(),
              p_.fx.data(), p_.fz.data());
    return;
  }
  // The vessel's displacement at t + dt (UpdateBodies computes the same value after the step).
  const double dv = (body_moves_[kVesselBody] ? motion_.Position(time_ + dt_) : 0.0) - vessel_z_at_build_;
  if (body_active_[kTubeBody]) {
    displacements_ =
        KickDriftCheck<true>(n, dt_, h, p_.x.data(), p_.z.data(), p_.vx.data(), p_.vz.data(), p_.vsx.data(),
                             p_.vsz.data(), p_.fx.data(), p_.fz.data(), x_at_build_.data(), z_at_build_.data(),
                             x_at_lab_build_.data(), z_at_lab_build_.data(), shift_x_, shift_z_, dv);
  } else {
    displacements_ = KickDriftCheck<false>(n, dt_, h, p_.x.data(), p_.z.data(), p_.vx.data(), p_.vz.data(),
                                           p_.vsx.data(), p_.vsz.data(), p_.fx.data(), p_.fz.data(), x_at_build_.data(),
                                           z_at_build_.data(), nullptr, nullptr, shift_x_, shift_z_, dv);
  }
  displacements_fresh_ = true;
}

void World::VerletSecondHalf() {
  Kick(p_.size(), 0.5 * dt_ * inv_mass_, p_.vx.data(), p_.vz.data(), p_.fx.data(), p_.fz.data());
  if (scene_.measure.energy) {
    energy_.kinetic = KineticEnergy();
  }
}

// 5-value Gear predictor (Pascal triangle on scaled derivatives).
void World::GearPredict() {
  const std::size_t n = p_.size();
  const double inv_dt = 1.0 / dt_;
  for (std::size_t i = 0; i < n; ++i) {
    double& r2x = gear_.r2x[i];
    double& r3x = gear_.r3x[i];
    const double r4x = gear_.r4x[i];
    p_.x[i] += dt_ * p_.vx[i] + r2x + r3x + r4x;
    p_.vx[i] += (2 * r2x + 3 * r3x + 4 * r4x) * inv_dt;
    r2x += 3 * r3x + 6 * r4x;
    r3x += 4 * r4x;
    double& r2z = gear_.r2z[i];
    double& r3z = gear_.r3z[i];
    const double r4z = gear_.r4z[i];
    p_.z[i] += dt_ * p_.vz[i] + r2z + r3z + r4z;
    p_.vz[i] += (2 * r2z + 3 * r3z + 4 * r4z) * inv_dt;
    r2z += 3 * r3z + 6 * r4z;
    r3z += 4 * r4z;
    p_.vsx[i] = p_.vx[i];
    p_.vsz[i] = p_.vz[i];
  }
}

// Corrector coefficients for second-order equations (Allen & Tildesley).
void World::GearCorrect() {
  constexpr double c0 = 19.0 / 120.0, c1 = 3.0 / 4.0, c3 = 1.0 / 2.0, c4 = 1.0 / 12.0;
  const std::size_t n = p_.size();
  const double h = 0.5 * dt_ * dt_ * inv_mass_;
  const double inv_dt = 1.0 / dt_;
  for (std::size_t i = 0; i < n; ++i) {
    const double ex = h * p_.fx[i] - gear_.r2x[i];
    p_.x[i] += c0 * ex;
    p_.vx[i] += c1 * ex * inv_dt;
    gear_.r2x[i] += ex;
    gear_.r3x[i] += c3 * ex;
    gear_.r4x[i] += c4 * ex;
    const double ez = h * p_.fz[i] - gear_.r2z[i];
    p_.z[i] += c0 * ez;
    p_.vz[i] += c1 * ez * inv_dt;
    gear_.r2z[i] += ez;
    gear_.r3z[i] += c3 * ez;
    gear_.r4z[i] += c4 * ez;
  }
  if (scene_.measure.energy) energy_.kinetic = KineticEnergy();
}

int World::NeedRebuild() {
  if (scene_.neighbour.method == NeighbourMethod::kBruteForce) return kRebuildAll;
  // A tiny allowance for the round-off of the displacements themselves.
  const double skin = scene_.neighbour.skin - 1e-9;
  const std::size_t n = p_.size();
  const double* __restrict x = p_.x.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict xb = x_at_build_.data();
  const double* __restrict zb = z_at_build_.data();
  // Mobile pairs: with u_i = d_i - c for any common vector c (d_i the
  // displacement since the build), |d_i - d_j| <= |u_i| + |u_j|, so no pair can
  // come into contact unseen while the two largest |u| sum to less than the
  // skin. c is the mean displacement of the previous check.
  // The vessel's walls (vessel frame): a disc at rest in that frame, so each
  // sub-particle may move a full skin relative to the vessel.
  const double cx = shift_x_, cz = shift_z_;
  const bool lab_walls = body_active_[kTubeBody];
  const double dv = body_z_[kVesselBody] - vessel_z_at_build_;
  const DisplacementMaxima disp =
      displacements_fresh_ ? displacements_
      : lab_walls ? MaxDisplacements<true>(n, x, z, xb, zb, x_at_lab_build_.data(), z_at_lab_build_.data(), cx, cz, dv)
                  : MaxDisplacements<false>(n, x, z, xb, zb, nullptr, nullptr, cx, cz, dv);
  displacements_fresh_ = false;
  const double inv_n = n > 0 ? 1.0 / static_cast<double>(n) : 0.0;
  shift_x_ = disp.sum_x * inv_n;
  shift_z_ = disp.sum_z * inv_n;
  int rebuild = kRebuildNone;
  const bool vessel_walls = vessel_wall_discs_ && (body_active_[kVesselBody] || body_active_[kExtensionBody]);
  if (vessel_walls && std::sqrt(disp.vessel2) >= skin) rebuild = kRebuildAll;
  if (std::sqrt(disp.mobile2) + std::sqrt(disp.mobile2_second) >= skin) rebuild = kRebuildAll;
  // The lab-fixed tube has its own list and a lab-frame criterion (a full
  // skin), so the vessel's motion does not force full rebuilds.
  if (lab_walls && std::sqrt(disp.lab2) >= skin) rebuild |= kRebuildLabWalls;
  return rebuild;
}

void World::RebuildNeighbours(bool lab_too) {
  offsets_.assign(body_z_.begin(), body_z_.end());
  if (scene_.neighbour.method == NeighbourMethod::kBruteForce) {
    select_active_.assign(body_active_.begin(), body_active_.end());
    neighbours_.BuildBruteForce(p_, walls_, offsets_, select_active_, scene_.vessel.wall_radius, scene_.neighbour.skin);
  } else {
    select_moving_.resize(kBodyCount);
    for (int b = 0; b < kBodyCount; ++b) select_moving_[b] = body_active_[b] && body_moves_[b];
    neighbours_.Build(p_, walls_, offsets_, select_moving_, scene_.vessel.wall_radius, scene_.neighbour.skin);
    if (lab_too) RebuildLabWalls();
  }
  x_at_build_ = p_.x;
  z_at_build_ = p_.z;
  vessel_z_at_build_ = body_z_[kVesselBody];
  shift_x_ = shift_z_ = 0.0;
  rebuild_needed_ = false;
}

void World::RebuildLabWalls() {
  offsets_.assign(body_z_.begin(), body_z_.end());
  select_fixed_.resize(kBodyCount);
  bool any = false;
  for (int b = 0; b < kBodyCount; ++b) {
    select_fixed_[b] = body_active_[b] && !body_moves_[b];
    any |= select_fixed_[b];
  }
  if (any || neighbours_.second_wall().size() > 0) {
    neighbours_.BuildSecondWalls(p_, walls_, offsets_, select_fixed_, scene_.vessel.wall_radius, scene_.neighbour.skin);
  }
  x_at_lab_build_ = p_.x;
  z_at_lab_build_ = p_.z;
}

void World::ComputeForces(PhaseTimer& timer) {
  const bool energy = scene_.measure.energy;
  const bool monitor = scene_.measure.monitors;
  if (energy && monitor) {
    ComputeForcesImpl<true, true>(timer);
  } else if (energy) {
    ComputeForcesImpl<true, false>(timer);
  } else if (monitor) {
    ComputeForcesImpl<false, true>(timer);
  } else {
    ComputeForcesImpl<false, false>(timer);
  }
}

// Internal springs of every grain with the fixed pattern of BuildBonds: the
// four centre-ring springs and the four adjacent ring-ring springs. The
// springs are the first forces of a step, so the grain's sums are stored, not added.
template <bool kEnergy>
void World::BondForces(ForceSums& sums) {
  const double arm = scene_.grains.centre_radius + scene_.grains.ring_radius;
  const double rest_axial = arm, rest_rim = std::numbers::sqrt2 * arm;
  const double k = bond_law_.k, gamma = bond_law_.gamma;
  double* __restrict fx = p_.fx.data();
  double* __restrict fz = p_.fz.data();
  const double* __restrict x = p_.x.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict vx = p_.vsx.data();
  const double* __restrict vz = p_.vsz.data();
  // Two grains per iteration, one in each lane (the last one of an odd count
  // in both lanes, lane 0 kept).
  V2 max_axial = {0.0, 0.0}, max_rim = {0.0, 0.0}, elastic = {0.0, 0.0}, lost = {0.0, 0.0};
  for (int g = 0; g < grain_count_; g += 2) {
    const std::size_t b0 = static_cast<std::size_t>(g) * kPoeschelSubParticles;
    const bool pair = g + 1 < grain_count_;
    const std::size_t b1 = pair ? b0 + kPoeschelSubParticles : b0;
    V2 px[5], pz[5], qx[5], qz[5], ax[5], az[5];
    V2 e_here = {0.0, 0.0}, l_here = {0.0, 0.0};
    for (int s = 0; s < 5; ++s) {
      px[s] = V2{x[b0 + s], x[b1 + s]};
      pz[s] = V2{z[b0 + s], z[b1 + s]};
      qx[s] = V2{vx[b0 + s], vx[b1 + s]};
      qz[s] = V2{vz[b0 + s], vz[b1 + s]};
      ax[s] = V2{0.0, 0.0};
      az[s] = V2{0.0, 0.0};
    }
    // One spring in both lanes; returns |stretch|. kGuarded: a degenerate
    // spring (d < 1e-12) is skipped and returns 0; unguarded, a degenerate
    // spring only raises `degenerate` (the pair of grains is then redone guarded).
    V2Mask degenerate = {0, 0};
    auto spring = [&]<bool kGuarded>(int a, int b, double rest) {
      const V2 dx = px[b] - px[a], dz = pz[b] - pz[a];
      const V2 d2 = dx * dx + dz * dz;
      const V2Mask live = d2 >= kMinDistance2;
      if constexpr (!kGuarded) degenerate |= ~live & (d2 < kMinDistance2);
      const V2 d = Sqrt(kGuarded ? (live ? d2 : V2{1.0, 1.0}) : d2);
      const V2 inv = 1.0 / d;
      const V2 nx = dx * inv, nz = dz * inv;
      const V2 stretch = d - rest;
      const V2 vn = (qx[b] - qx[a]) * nx + (qz[b] - qz[a]) * nz;
      V2 f = k * stretch + gamma * vn;
      if constexpr (kGuarded) f = live ? f : V2{0.0, 0.0};
      const V2 fxs = f * nx, fzs = f * nz;
      ax[a] += fxs;
      az[a] += fzs;
      ax[b] -= fxs;
      az[b] -= fzs;
      if constexpr (kEnergy) {
        const V2 e = 0.5 * k * stretch * stretch, l = (f - k * stretch) * vn;
        e_here += kGuarded ? (live ? e : V2{0.0, 0.0}) : e;
        l_here += kGuarded ? (live ? l : V2{0.0, 0.0}) : l;
      }
      return kGuarded ? (live ? Abs(stretch) : V2{0.0, 0.0}) : Abs(stretch);
    };
    auto all_springs = [&]<bool kGuarded>() {
      const V2 s1 = spring.template operator()<kGuarded>(0, 1, rest_axial);
      const V2 s2 = spring.template operator()<kGuarded>(0, 2, rest_axial);
      const V2 s3 = spring.template operator()<kGuarded>(0, 3, rest_axial);
      const V2 s4 = spring.template operator()<kGuarded>(0, 4, rest_axial);
      const V2 r1 = spring.template operator()<kGuarded>(1, 2, rest_rim);
      const V2 r2 = spring.template operator()<kGuarded>(2, 3, rest_rim);
      const V2 r3 = spring.template operator()<kGuarded>(3, 4, rest_rim);
      const V2 r4 = spring.template operator()<kGuarded>(4, 1, rest_rim);
      return std::pair{Max(Max(s1, s2), Max(s3, s4)), Max(Max(r1, r2), Max(r3, r4))};
    };
    auto [axial, rim] = all_springs.template operator()<false>();
    if (degenerate[0] | degenerate[1]) {  // practically never: start again with the guard
      for (int s = 0; s < 5; ++s) ax[s] = az[s] = V2{0.0, 0.0};
      e_here = l_here = V2{0.0, 0.0};
      std::tie(axial, rim) = all_springs.template operator()<true>();
    }
    max_axial = Max(max_axial, axial);
    max_rim = Max(max_rim, rim);
    for (int s = 0; s < 5; ++s) {
      fx[b0 + s] = ax[s][0];
      fz[b0 + s] = az[s][0];
    }
    if (pair) {
      for (int s = 0; s < 5; ++s) {
        fx[b1 + s] = ax[s][1];
        fz[b1 + s] = az[s][1];
      }
    } else {
      e_here[1] = 0.0;  // the duplicated lane counts once
      l_here[1] = 0.0;
    }
    if constexpr (kEnergy) {
      elastic += e_here;
      lost += l_here;
    }
  }
  // Division by a positive constant is monotone, so max(|s|) / l = max(|s| / l).
  const double axial = std::max(max_axial[0], max_axial[1]), rim = std::max(max_rim[0], max_rim[1]);
  monitors_.max_spring_strain = std::max(monitors_.max_spring_strain, std::max(axial / rest_axial, rim / rest_rim));
  if constexpr (kEnergy) {
    sums.elastic += elastic[0] + elastic[1];
    sums.lost += lost[0] + lost[1];
  }
}

// Grain-grain contacts of one pair class (one rest length). First the listed
// pairs in contact are picked out without a branch, then their forces are
// evaluated and added.
template <bool kEnergy, bool kMonitor>
void World::PairForces(const PairList& pairs, int pair_class, double rest, ForceSums& sums) {
  const std::size_t begin = pairs.ClassBegin(pair_class), end = pairs.ClassEnd(pair_class);
  if (begin == end) return;
  const std::int32_t* __restrict pa = pairs.i.data() + begin;
  const std::int32_t* __restrict pb = pairs.j.data() + begin;
  const std::size_t m = end - begin;
  const double* __restrict x = p_.x.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict vx = p_.vsx.data();
  const double* __restrict vz = p_.vsz.data();
  double* __restrict fx = p_.fx.data();
  double* __restrict fz = p_.fz.data();
  if (contact_.size() < m) contact_.resize(m);
  std::int32_t* __restrict contact = contact_.data();
  const double rest2 = rest * rest;
  std::size_t count = 0;
  for (std::size_t q = 0; q < m; ++q) {
    const std::size_t a = static_cast<std::size_t>(pa[q]), b = static_cast<std::size_t>(pb[q]);
    const double dx = x[b] - x[a], dz = z[b] - z[a];
    const double d2 = dx * dx + dz * dz;
    contact[count] = static_cast<std::int32_t>(q);
    count += (d2 < rest2) & (d2 >= kMinDistance2);
  }
  const double k = contact_law_.k, gamma = contact_law_.gamma;
  const bool clip = contact_law_.clip_tensile;
  double max_overlap = 0.0, elastic = 0.0, lost = 0.0;
  V2 overlap2 = {0.0, 0.0};
  // Adds the force f n on a from b (and its opposite on b), in contact order.
  auto apply = [&](std::size_t a, std::size_t b, double f, double nx, double nz, double stretch, double vn) {
    const double fxq = f * nx, fzq = f * nz;
    fx[a] += fxq;
    fz[a] += fzq;
    fx[b] -= fxq;
    fz[b] -= fzq;
    if constexpr (kEnergy) {
      elastic += 0.5 * k * stretch * stretch;
      lost += (f - k * stretch) * vn;
    }
  };
  std::size_t c = 0;
  for (; c + 2 <= count; c += 2) {
    const std::size_t q0 = static_cast<std::size_t>(contact[c]), q1 = static_cast<std::size_t>(contact[c + 1]);
    const std::size_t a0 = static_cast<std::size_t>(pa[q0]), b0 = static_cast<std::size_t>(pb[q0]);
    const std::size_t a1 = static_cast<std::size_t>(pa[q1]), b1 = static_cast<std::size_t>(pb[q1]);
    const V2 dx = V2{x[b0], x[b1]} - V2{x[a0], x[a1]};
    const V2 dz = V2{z[b0], z[b1]} - V2{z[a0], z[a1]};
    const V2 d = Sqrt(dx * dx + dz * dz);
    const V2 inv = 1.0 / d;
    const V2 nx = dx * inv, nz = dz * inv;
    const V2 stretch = d - rest;
    const V2 vn = (V2{vx[b0], vx[b1]} - V2{vx[a0], vx[a1]}) * nx + (V2{vz[b0], vz[b1]} - V2{vz[a0], vz[a1]}) * nz;
    V2 f = k * stretch + gamma * vn;
    if (clip) f = V2{std::min(f[0], 0.0), std::min(f[1], 0.0)};
    apply(a0, b0, f[0], nx[0], nz[0], stretch[0], vn[0]);
    apply(a1, b1, f[1], nx[1], nz[1], stretch[1], vn[1]);
    if constexpr (kMonitor) overlap2 = overlap2 < -stretch ? -stretch : overlap2;
  }
  if (c < count) {
    const std::size_t q = static_cast<std::size_t>(contact[c]);
    const std::size_t a = static_cast<std::size_t>(pa[q]), b = static_cast<std::size_t>(pb[q]);
    const double dx = x[b] - x[a], dz = z[b] - z[a];
    const double d = std::sqrt(dx * dx + dz * dz);
    const double inv = 1.0 / d;
    const double nx = dx * inv, nz = dz * inv;
    const double stretch = d - rest;
    const double vn = (vx[b] - vx[a]) * nx + (vz[b] - vz[a]) * nz;
    double f = k * stretch + gamma * vn;
    if (clip) f = std::min(f, 0.0);
    apply(a, b, f, nx, nz, stretch, vn);
    if constexpr (kMonitor) max_overlap = std::max(max_overlap, -stretch);
  }
  max_overlap = std::max(max_overlap, std::max(overlap2[0], overlap2[1]));
  if constexpr (kMonitor) {
    double& mo = monitors_.max_overlap[ClassOfMobilePair(static_cast<std::uint8_t>(pair_class), 0)];
    mo = std::max(mo, max_overlap);
  }
  if constexpr (kEnergy) {
    sums.elastic += elastic;
    sums.lost += lost;
  }
}

// Grain-wall contacts: the same law, with the wall disc's prescribed velocity.
template <bool kEnergy, bool kMonitor>
void World::WallContacts(const PairList& wall_pairs, ForceSums& sums) {
  const double* __restrict x = p_.x.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict vx = p_.vsx.data();
  const double* __restrict vz = p_.vsz.data();
  double* __restrict fx = p_.fx.data();
  double* __restrict fz = p_.fz.data();
  const double k = contact_law_.k;
  for (int cls = 0; cls < 2; ++cls) {
    const double rest = wall_rest_[cls], rest2 = rest * rest;
    double max_overlap = 0.0;
    for (std::size_t q = wall_pairs.ClassBegin(cls); q < wall_pairs.ClassEnd(cls); ++q) {
      const int i = wall_pairs.i[q], w = wall_pairs.j[q];
      const int body = walls_.body[w];
      const double wvz = body_vz_[body];
      const double dx = walls_.x[w] - x[i], dz = walls_.z[w] + body_z_[body] - z[i];
      const double d2 = dx * dx + dz * dz;
      if (d2 >= rest2 || d2 < kMinDistance2) continue;
      const double d = std::sqrt(d2);
      const double nx = dx / d, nz = dz / d;
      const double stretch = d - rest;
      const double vn = (0.0 - vx[i]) * nx + (wvz - vz[i]) * nz;
      const double f = contact_law_.Evaluate(stretch, vn);
      fx[i] += f * nx;
      fz[i] += f * nz;
      sums.wall_fz += f * nz;
      if constexpr (kEnergy) {
        sums.elastic += contact_law_.Energy(stretch);
        sums.lost += (f - k * stretch) * vn;
        sums.gained += f * nz * wvz;
      }
      if constexpr (kMonitor) max_overlap = std::max(max_overlap, -stretch);
    }
    if constexpr (kMonitor) {
      double& mo = monitors_.max_overlap[kCentreWall + cls];
      mo = std::max(mo, max_overlap);
    }
  }
}

template <bool kEnergy, bool kMonitor>
void World::ComputeForcesImpl(PhaseTimer& timer) {
  const std::size_t n = p_.size();
  double* __restrict fx = p_.fx.data();
  double* __restrict fz = p_.fz.data();
  const double* __restrict x = p_.x.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict vx = p_.vsx.data();
  const double* __restrict vz = p_.vsz.data();
  const double* __restrict radius = p_.radius.data();
  ForceSums sums;

  // Internal springs: always on, never clipped. They store the first forces.
  if (per_grain_ == kPoeschelSubParticles) {
    BondForces<kEnergy>(sums);
  } else {
    std::fill(p_.fx.begin(), p_.fx.end(), 0.0);
    std::fill(p_.fz.begin(), p_.fz.end(), 0.0);
  }
  timer.Lap(Phase::kBonds);

  // Grain-grain contacts, one kernel per pair class.
  const PairList& pairs = neighbours_.mobile();
  for (int cls = 0; cls < 3; ++cls) PairForces<kEnergy, kMonitor>(pairs, cls, pair_rest_[cls], sums);
  timer.Lap(Phase::kPairs);

  // Grain-wall contacts: the same law, with the wall disc's prescribed velocity.
  WallContacts<kEnergy, kMonitor>(neighbours_.wall(), sums);
  WallContacts<kEnergy, kMonitor>(neighbours_.second_wall(), sums);
  double& elastic = sums.elastic;
  double& lost = sums.lost;
  double& gained = sums.gained;
  double& wall_fz = sums.wall_fz;

  const double vessel_z = body_z_[kVesselBody];
  const double vessel_vz = body_vz_[kVesselBody];
  if (scene_.vessel.walls == WallKind::kFlat) {
    // Flat floor at the vessel's bottom line and flat side walls: the pair law
    // against the closest wall point, rest length = the disc radius.
    const double width = scene_.vessel.width;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = radius[i];
      const double floor_gap = z[i] - vessel_z;
      if (floor_gap < r) {
        const double vn = vz[i] - vessel_vz;  // n = (0, -1)
        const double f = contact_law_.Evaluate(floor_gap - r, vn);
        fz[i] -= f;
        wall_fz -= f;
        if constexpr (kEnergy) {
          elastic += contact_law_.Energy(floor_gap - r);
          lost += (f - contact_law_.k * (floor_gap - r)) * vn;
          gained += -f * vessel_vz;
        }
        if constexpr (kMonitor) {
          monitors_.max_overlap[kCentreWall] = std::max(monitors_.max_overlap[kCentreWall], r - floor_gap);
        }
      }
      const double left_gap = x[i];
      if (left_gap < r) {
        const double vn = vx[i];  // n = (-1, 0)
        const double f = contact_law_.Evaluate(left_gap - r, vn);
        fx[i] -= f;
        if constexpr (kEnergy) {
          elastic += contact_law_.Energy(left_gap - r);
          lost += (f - contact_law_.k * (left_gap - r)) * vn;
        }
      }
      const double right_gap = width - x[i];
      if (right_gap < r) {
        const double vn = -vx[i];  // n = (+1, 0)
        const double f = contact_law_.Evaluate(right_gap - r, vn);
        fx[i] += f;
        if constexpr (kEnergy) {
          elastic += contact_law_.Energy(right_gap - r);
          lost += (f - contact_law_.k * (right_gap - r)) * vn;
        }
      }
    }
  }

  if (scene_.plate.enabled) {
    const double kp = scene_.plate.k;
    for (std::size_t i = 0; i < n; ++i) {
      const double depth = vessel_z - z[i];
      if (depth <= 0.0) continue;
      const double f = kp * depth;
      fz[i] += f;
      wall_fz += f;
      if constexpr (kEnergy) {
        elastic += 0.5 * kp * depth * depth;
        gained += f * vessel_vz;
      }
      if constexpr (kMonitor) {
        monitors_.max_overlap[kPlate] = std::max(monitors_.max_overlap[kPlate], depth);
      }
    }
  }

  if (scene_.containment.enabled) {
    const double kc = scene_.containment.k;
    const double width = scene_.vessel.width;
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
      if constexpr (kEnergy) elastic += 0.5 * kc * depth * depth;
    }
    monitors_.containment_activations += activations;
  }
  timer.Lap(Phase::kWalls);

  double gravity_energy = 0.0;
  if (scene_.gravity.enabled) {
    const double weight = scene_.grains.sub_mass * scene_.gravity.g;
    AddConstant(n, -weight, fz);
    if constexpr (kEnergy) {
      for (std::size_t i = 0; i < n; ++i) gravity_energy += weight * z[i];
    }
  }
  if (drag_ != 0.0) {
    for (std::size_t i = 0; i < n; ++i) {
      fx[i] -= drag_ * vx[i];
      fz[i] -= drag_ * vz[i];
      if constexpr (kEnergy) lost += drag_ * (vx[i] * vx[i] + vz[i] * vz[i]);
    }
  }
  wall_fz_ = wall_fz;
  if constexpr (kEnergy) {
    energy_.elastic = elastic;
    energy_.gravity = gravity_energy;
    if (have_power_) {
      energy_.dissipated += 0.5 * dt_ * (power_lost_ + lost);
      energy_.wall_work += 0.5 * dt_ * (power_in_ + gained);
    }
    power_lost_ = lost;
    power_in_ = gained;
    have_power_ = true;
    energy_.kinetic = KineticEnergy();
  }
  timer.Lap(Phase::kFields);
}

double World::KineticEnergy() const {
  double sum = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) sum += p_.vx[i] * p_.vx[i] + p_.vz[i] * p_.vz[i];
  return 0.5 * scene_.grains.sub_mass * sum;
}

std::optional<Failure> World::CheckHealth() const {
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p_.x[i]) || !std::isfinite(p_.z[i]) || !std::isfinite(p_.vx[i]) || !std::isfinite(p_.vz[i])) {
      return Failure{"non-finite state (NaN or Inf) in sub-particle " + std::to_string(i), step_};
    }
  }
  for (std::size_t b = 0; b < bonds_.size(); ++b) {
    const int i = bonds_.i[b], j = bonds_.j[b];
    const double d = std::hypot(p_.x[j] - p_.x[i], p_.z[j] - p_.z[i]);
    const double strain = std::abs(d - bonds_.rest[b]) / bonds_.rest[b];
    if (strain > scene_.run.torn_strain) {
      const std::size_t c = static_cast<std::size_t>(p_.grain[i]) * per_grain_;
      return Failure{"grain " + std::to_string(p_.grain[i]) + " torn apart (spring " + std::to_string(i % per_grain_) +
                         "-" + std::to_string(j % per_grain_) + " strain " + std::to_string(strain) + " > " +
                         std::to_string(scene_.run.torn_strain) + ") at x = " + std::to_string(p_.x[c]) +
                         ", z = " + std::to_string(p_.z[c] - body_z_[kVesselBody]) + " in the vessel frame",
                     step_};
    }
  }
  const double width = scene_.vessel.width;
  const double margin = std::max(scene_.grains.centre_radius, scene_.grains.disc_radius) * 4;
  const double top = 20.0 * std::max(scene_.vessel.height, scene_.init.fill_height);
  const double vz0 = body_z_[kVesselBody];
  for (std::size_t i = 0; i < n; i += per_grain_) {
    const double cx = p_.x[i], cz = p_.z[i] - vz0;
    if (cx < -width / 2 || cx > 1.5 * width || cz < -margin || cz > top) {
      return Failure{"grain " + std::to_string(p_.grain[i]) + " escaped the vessel (at x = " + std::to_string(cx) +
                         ", z = " + std::to_string(cz) + " in the vessel frame)",
                     step_};
    }
  }
  return std::nullopt;
}

int World::CountTunnelling() const {
  if (per_grain_ == 1) return 0;
  const double rc = scene_.grains.centre_radius;
  int count = 0;
  const PairList& pairs = neighbours_.mobile();
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const int i = pairs.i[q], j = pairs.j[q];
    if (p_.kind[i] == p_.kind[j]) continue;
    if (std::hypot(p_.x[j] - p_.x[i], p_.z[j] - p_.z[i]) < rc) ++count;
  }
  return count;
}

int World::CountBelowBottom() const {
  const double bottom = body_z_[kVesselBody];
  return static_cast<int>(std::count_if(p_.z.begin(), p_.z.end(), [bottom](double z) { return z < bottom; }));
}

int World::CountFoldedGrains() const {
  if (per_grain_ != 5) return 0;
  const double arm = scene_.grains.centre_radius + scene_.grains.ring_radius;
  const double arm2 = arm * arm;
  int count = 0;
  for (std::size_t b = 0; b + 4 < p_.size(); b += 5) {
    const double x13 = p_.x[b + 1] - p_.x[b + 3], z13 = p_.z[b + 1] - p_.z[b + 3];
    const double x24 = p_.x[b + 2] - p_.x[b + 4], z24 = p_.z[b + 2] - p_.z[b + 4];
    if (std::min(x13 * x13 + z13 * z13, x24 * x24 + z24 * z24) < arm2) ++count;
  }
  return count;
}

int World::CountGrainsOutside() const {
  const double bottom = body_z_[kVesselBody];
  int count = 0;
  for (std::size_t i = 0; i < p_.size(); i += per_grain_) {
    if (p_.x[i] < 0.0 || p_.x[i] > scene_.vessel.width || p_.z[i] < bottom) ++count;
  }
  return count;
}

}  // namespace vibrobed
