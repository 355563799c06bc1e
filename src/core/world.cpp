#include "vibrobed/core/world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "vibrobed/core/scene_checks.hpp"

namespace vibrobed {
namespace {
constexpr int kPoeschelSubParticles = 5;
constexpr long kHealthInterval = 50;      // steps between blow-up checks
constexpr double kMinDistance2 = 1e-24;   // SPEC: pairs closer than 1e-12 are skipped

inline int ClassOfMobilePair(std::uint8_t a, std::uint8_t b) { return a + b; }  // 0 cc, 1 cr, 2 rr
inline int ClassOfWallPair(std::uint8_t a) { return kCentreWall + a; }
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
  if (scene_.tube.enabled) {
    const int count = static_cast<int>(std::lround(scene_.tube.hc / v.spacing));
    for (double side_x : {v.width / 2 - scene_.tube.dc / 2, v.width / 2 + scene_.tube.dc / 2}) {
      for (int k = 0; k <= count; ++k) add(side_x, scene_.tube.hs + k * v.spacing, kTubeBody);
    }
  }
  body_active_ = {true, false, scene_.tube.enabled};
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
  body_active_[body] = active && std::any_of(walls_.body.begin(), walls_.body.end(),
                                             [body](std::uint8_t b) { return b == body; });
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

  const Rebuild rebuild = rebuild_needed_ ? Rebuild::kAll : NeedRebuild();
  if (rebuild == Rebuild::kAll) {
    RebuildNeighbours();
  } else if (rebuild == Rebuild::kLabWalls) {
    RebuildLabWalls();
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
void World::VerletFirstHalf() {
  const double h = 0.5 * dt_ * inv_mass_;
  const std::size_t n = p_.size();
  double* __restrict x = p_.x.data();
  double* __restrict z = p_.z.data();
  double* __restrict vx = p_.vx.data();
  double* __restrict vz = p_.vz.data();
  double* __restrict vsx = p_.vsx.data();
  double* __restrict vsz = p_.vsz.data();
  const double* __restrict fx = p_.fx.data();
  const double* __restrict fz = p_.fz.data();
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += h * fx[i];
    vz[i] += h * fz[i];
    x[i] += dt_ * vx[i];
    z[i] += dt_ * vz[i];
    vsx[i] = vx[i] + h * fx[i];
    vsz[i] = vz[i] + h * fz[i];
  }
}

void World::VerletSecondHalf() {
  const double h = 0.5 * dt_ * inv_mass_;
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i) {
    p_.vx[i] += h * p_.fx[i];
    p_.vz[i] += h * p_.fz[i];
  }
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

World::Rebuild World::NeedRebuild() const {
  if (scene_.neighbour.method == NeighbourMethod::kBruteForce) return Rebuild::kAll;
  const double half_skin2 = 0.25 * scene_.neighbour.skin * scene_.neighbour.skin;
  const double dv = body_z_[kVesselBody] - vessel_z_at_build_;
  // Pair distances do not depend on the frame, so mobile pairs and the
  // vessel's walls use displacements in the vessel frame; the lab-fixed tube
  // has its own list and a lab-frame criterion, so the vessel's motion does
  // not force full rebuilds.
  const bool lab_walls = body_active_[kTubeBody];
  const std::size_t n = p_.size();
  double max_vessel = 0.0, max_lab = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = p_.x[i] - x_at_build_[i];
    const double dz = p_.z[i] - z_at_build_[i] - dv;
    max_vessel = std::max(max_vessel, dx * dx + dz * dz);
  }
  if (max_vessel > half_skin2) return Rebuild::kAll;
  if (lab_walls) {
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = p_.x[i] - x_at_lab_build_[i];
      const double dz = p_.z[i] - z_at_lab_build_[i];
      max_lab = std::max(max_lab, dx * dx + dz * dz);
    }
    if (max_lab > half_skin2) return Rebuild::kLabWalls;
  }
  return Rebuild::kNone;
}

void World::RebuildNeighbours() {
  std::vector<double> offsets(body_z_.begin(), body_z_.end());
  if (scene_.neighbour.method == NeighbourMethod::kBruteForce) {
    std::vector<bool> active(body_active_.begin(), body_active_.end());
    neighbours_.BuildBruteForce(p_, walls_, offsets, active, scene_.vessel.wall_radius, scene_.neighbour.skin);
  } else {
    std::vector<bool> moving(kBodyCount);
    for (int b = 0; b < kBodyCount; ++b) moving[b] = body_active_[b] && body_moves_[b];
    neighbours_.Build(p_, walls_, offsets, moving, scene_.vessel.wall_radius, scene_.neighbour.skin);
    RebuildLabWalls();
  }
  x_at_build_ = p_.x;
  z_at_build_ = p_.z;
  vessel_z_at_build_ = body_z_[kVesselBody];
  rebuild_needed_ = false;
}

void World::RebuildLabWalls() {
  std::vector<double> offsets(body_z_.begin(), body_z_.end());
  std::vector<bool> fixed(kBodyCount);
  for (int b = 0; b < kBodyCount; ++b) fixed[b] = body_active_[b] && !body_moves_[b];
  neighbours_.BuildSecondWalls(p_, walls_, offsets, fixed, scene_.vessel.wall_radius, scene_.neighbour.skin);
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

template <bool kEnergy, bool kMonitor>
void World::WallContacts(const PairList& wall_pairs, double& elastic, double& lost, double& gained, double& wall_fz) {
  const double* __restrict x = p_.x.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict vx = p_.vsx.data();
  const double* __restrict vz = p_.vsz.data();
  const double* __restrict radius = p_.radius.data();
  double* __restrict fx = p_.fx.data();
  double* __restrict fz = p_.fz.data();
  const double wall_r = scene_.vessel.wall_radius;
  for (std::size_t q = 0; q < wall_pairs.size(); ++q) {
    const int i = wall_pairs.i[q], w = wall_pairs.j[q];
    const int body = walls_.body[w];
    const double wvz = body_vz_[body];
    const double dx = walls_.x[w] - x[i], dz = walls_.z[w] + body_z_[body] - z[i];
    const double rest = radius[i] + wall_r;
    const double d2 = dx * dx + dz * dz;
    if (d2 >= rest * rest || d2 < kMinDistance2) continue;
    const double d = std::sqrt(d2);
    const double nx = dx / d, nz = dz / d;
    const double stretch = d - rest;
    const double vn = (0.0 - vx[i]) * nx + (wvz - vz[i]) * nz;
    const double f = contact_law_.Evaluate(stretch, vn);
    fx[i] += f * nx;
    fz[i] += f * nz;
    wall_fz += f * nz;
    if constexpr (kEnergy) {
      elastic += contact_law_.Energy(stretch);
      lost += (f - contact_law_.k * stretch) * vn;
      gained += f * nz * wvz;
    }
    if constexpr (kMonitor) {
      double& m = monitors_.max_overlap[ClassOfWallPair(p_.kind[i])];
      m = std::max(m, -stretch);
    }
  }

}

template <bool kEnergy, bool kMonitor>
void World::ComputeForcesImpl(PhaseTimer& timer) {
  const std::size_t n = p_.size();
  std::fill(p_.fx.begin(), p_.fx.end(), 0.0);
  std::fill(p_.fz.begin(), p_.fz.end(), 0.0);
  double* __restrict fx = p_.fx.data();
  double* __restrict fz = p_.fz.data();
  const double* __restrict x = p_.x.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict vx = p_.vsx.data();
  const double* __restrict vz = p_.vsz.data();
  double elastic = 0.0, lost = 0.0, gained = 0.0, wall_fz = 0.0;

  // Internal springs: always on, never clipped.
  double max_strain = monitors_.max_spring_strain;
  for (std::size_t b = 0; b < bonds_.size(); ++b) {
    const int i = bonds_.i[b], j = bonds_.j[b];
    const double dx = x[j] - x[i], dz = z[j] - z[i];
    const double d2 = dx * dx + dz * dz;
    if (d2 < kMinDistance2) continue;
    const double d = std::sqrt(d2);
    const double nx = dx / d, nz = dz / d;
    const double stretch = d - bonds_.rest[b];
    const double vn = (vx[j] - vx[i]) * nx + (vz[j] - vz[i]) * nz;
    const double f = bond_law_.Evaluate(stretch, vn);
    fx[i] += f * nx;
    fz[i] += f * nz;
    fx[j] -= f * nx;
    fz[j] -= f * nz;
    max_strain = std::max(max_strain, std::abs(stretch) / bonds_.rest[b]);
    if constexpr (kEnergy) {
      elastic += bond_law_.Energy(stretch);
      lost += (f - bond_law_.k * stretch) * vn;
    }
  }
  monitors_.max_spring_strain = max_strain;
  timer.Lap(Phase::kBonds);

  // Grain-grain contacts.
  const PairList& pairs = neighbours_.mobile();
  const double* __restrict radius = p_.radius.data();
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const int i = pairs.i[q], j = pairs.j[q];
    const double dx = x[j] - x[i], dz = z[j] - z[i];
    const double rest = radius[i] + radius[j];
    const double d2 = dx * dx + dz * dz;
    if (d2 >= rest * rest || d2 < kMinDistance2) continue;
    const double d = std::sqrt(d2);
    const double nx = dx / d, nz = dz / d;
    const double stretch = d - rest;
    const double vn = (vx[j] - vx[i]) * nx + (vz[j] - vz[i]) * nz;
    const double f = contact_law_.Evaluate(stretch, vn);
    fx[i] += f * nx;
    fz[i] += f * nz;
    fx[j] -= f * nx;
    fz[j] -= f * nz;
    if constexpr (kEnergy) {
      elastic += contact_law_.Energy(stretch);
      lost += (f - contact_law_.k * stretch) * vn;
    }
    if constexpr (kMonitor) {
      double& m = monitors_.max_overlap[ClassOfMobilePair(p_.kind[i], p_.kind[j])];
      m = std::max(m, -stretch);
    }
  }
  timer.Lap(Phase::kPairs);

  // Grain-wall contacts: the same law, with the wall disc's prescribed velocity.
  WallContacts<kEnergy, kMonitor>(neighbours_.wall(), elastic, lost, gained, wall_fz);
  WallContacts<kEnergy, kMonitor>(neighbours_.second_wall(), elastic, lost, gained, wall_fz);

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
    for (std::size_t i = 0; i < n; ++i) fz[i] -= weight;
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
    if (!std::isfinite(p_.x[i]) || !std::isfinite(p_.z[i]) || !std::isfinite(p_.vx[i]) ||
        !std::isfinite(p_.vz[i])) {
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
                         "-" + std::to_string(j % per_grain_) + " strain " + std::to_string(strain) +
                         " > " + std::to_string(scene_.run.torn_strain) + ") at x = " + std::to_string(p_.x[c]) +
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
      return Failure{"grain " + std::to_string(p_.grain[i]) + " escaped the vessel (at x = " +
                         std::to_string(cx) + ", z = " + std::to_string(cz) + " in the vessel frame)",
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

int World::CountGrainsOutside() const {
  const double bottom = body_z_[kVesselBody];
  int count = 0;
  for (std::size_t i = 0; i < p_.size(); i += per_grain_) {
    if (p_.x[i] < 0.0 || p_.x[i] > scene_.vessel.width || p_.z[i] < bottom) ++count;
  }
  return count;
}

}  // namespace vibrobed
