// The serial DEM world: construction, the step as an ordered list of timed
// phases, and the orchestration of the kernels each phase calls. The kernels
// themselves are free functions over the particle arrays, one file per phase:
//   integrate.cpp          Verlet kick-drift / kick, Gear predict / correct
//   rebuild_criterion.cpp  the lists' displacement criterion (fused with the kick-drift)
//   neighbour_list.cpp     the list builds
//   forces/bonds.cpp       internal springs
//   forces/pairs.cpp       grain-grain contacts, one kernel per pair class
//   forces/walls.cpp       disc walls, flat walls, plate, containment
//   forces/fields.cpp      gravity, drag
//   health.cpp             blow-up checks
//   measure/strobe_monitors.cpp  counts sampled at the strobes
#include "vibrobed/core/world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "forces/forces.hpp"
#include "health.hpp"
#include "integrate.hpp"
#include "measure/strobe_monitors.hpp"
#include "rebuild_criterion.hpp"

namespace vibrobed {
namespace {
constexpr int kPoeschelSubParticles = 5;
constexpr long kHealthInterval = 50;  // steps between blow-up checks
}  // namespace

World::World(const SceneDef& scene) : scene_(scene), plan_(StepPlan::For(scene)) {
  grain_count_ = scene.grains.count;
  per_grain_ = plan_.per_grain;
  dt_ = plan_.dt;
  inv_mass_ = 1.0 / scene.grains.sub_mass;
  // Stiffnesses and dashpots as StepPlan resolved them (contact.stiffness_scale).
  const double damping = scene.internal_damping ? plan_.contact_gamma : 0.0;
  bond_law_ = SpringDashpot{plan_.contact_k, damping, false};
  contact_law_ = SpringDashpot{plan_.contact_k, plan_.contact_gamma, scene.contact.clip_tensile};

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
  tube_rest_ = {kind_radius_[0] + TubeDiscRadius(scene), kind_radius_[1] + TubeDiscRadius(scene)};
  tube_flat_ = HasFlatTube(scene);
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
  // columns = false: the no-tube control; flat columns are no discs (FlatColumnForces).
  const bool tube_discs = scene_.tube.enabled && scene_.tube.columns && scene_.tube.walls == WallKind::kDiscs;
  if (tube_discs) {
    const double spacing = TubeSpacing(scene_);
    const int count = static_cast<int>(std::lround(scene_.tube.hc / spacing));
    for (double side_x : {v.width / 2 - scene_.tube.dc / 2, v.width / 2 + scene_.tube.dc / 2}) {
      for (int k = 0; k <= count; ++k) add(side_x, scene_.tube.hs + k * spacing, kTubeBody);
    }
  }
  body_active_ = {true, false, tube_discs};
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
  if (scene_.run.integrator == Integrator::kGear) GearStart(dt_, inv_mass_, p_, gear_);
}

void World::Step() {
  if (failure_) return;
  PhaseTimer timer(profile_);
  const bool gear = scene_.run.integrator == Integrator::kGear;
  if (gear) {
    GearPredict(dt_, p_, gear_);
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
    GearCorrect(dt_, inv_mass_, p_, gear_);
    if (scene_.measure.energy) energy_.kinetic = KineticEnergy();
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
  DisplacementReference ref{x_at_build_.data(), z_at_build_.data(), body_active_[kTubeBody],
                            x_at_lab_build_.data(), z_at_lab_build_.data(), shift_x_, shift_z_, 0.0};
  // The vessel's displacement at t + dt (UpdateBodies computes the same value after the step).
  ref.vessel_dz = (body_moves_[kVesselBody] ? motion_.Position(time_ + dt_) : 0.0) - vessel_z_at_build_;
  displacements_ = KickDriftCheck(n, dt_, h, p_.x.data(), p_.z.data(), p_.vx.data(), p_.vz.data(), p_.vsx.data(),
                                  p_.vsz.data(), p_.fx.data(), p_.fz.data(), ref);
  displacements_fresh_ = true;
}

void World::VerletSecondHalf() {
  Kick(p_.size(), 0.5 * dt_ * inv_mass_, p_.vx.data(), p_.vz.data(), p_.fx.data(), p_.fz.data());
  if (scene_.measure.energy) energy_.kinetic = KineticEnergy();
}

int World::NeedRebuild() {
  if (scene_.neighbour.method == NeighbourMethod::kBruteForce) return kRebuildAll;
  const std::size_t n = p_.size();
  const bool lab_walls = body_active_[kTubeBody];
  const DisplacementReference ref{x_at_build_.data(),     z_at_build_.data(),     lab_walls,
                                  x_at_lab_build_.data(), z_at_lab_build_.data(), shift_x_,
                                  shift_z_,               body_z_[kVesselBody] - vessel_z_at_build_};
  const DisplacementMaxima disp = displacements_fresh_ ? displacements_ : ScanDisplacements(n, p_.x.data(), p_.z.data(), ref);
  displacements_fresh_ = false;
  // The next check's common shift: the mean displacement of this one.
  const double inv_n = n > 0 ? 1.0 / static_cast<double>(n) : 0.0;
  shift_x_ = disp.sum_x * inv_n;
  shift_z_ = disp.sum_z * inv_n;
  const bool vessel_walls = vessel_wall_discs_ && (body_active_[kVesselBody] || body_active_[kExtensionBody]);
  return RebuildCriterion(disp, scene_.neighbour.skin, vessel_walls, lab_walls);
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
    neighbours_.BuildSecondWalls(p_, walls_, offsets_, select_fixed_, TubeDiscRadius(scene_), scene_.neighbour.skin);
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

// The force phases in their fixed order (the order of the sums is part of the bits).
template <bool kEnergy, bool kMonitor>
void World::ComputeForcesImpl(PhaseTimer& timer) {
  ForceSums sums;
  // Internal springs: always on, never clipped. They store the first forces.
  if (per_grain_ == kPoeschelSubParticles) {
    const double arm = scene_.grains.centre_radius + scene_.grains.ring_radius;
    BondForces<kEnergy>(p_, grain_count_, arm, bond_law_, sums, monitors_.max_spring_strain);
  } else {
    std::fill(p_.fx.begin(), p_.fx.end(), 0.0);
    std::fill(p_.fz.begin(), p_.fz.end(), 0.0);
  }
  timer.Lap(Phase::kBonds);

  const PairList& pairs = neighbours_.mobile();
  for (int cls = 0; cls < 3; ++cls) {
    PairForces<kEnergy, kMonitor>(p_, pairs, cls, pair_rest_[cls], contact_law_, contact_, sums,
                                  monitors_.max_overlap[cls]);
  }
  timer.Lap(Phase::kPairs);

  const BodyState bodies{body_z_.data(), body_vz_.data()};
  WallDiscForces<kEnergy, kMonitor>(p_, walls_, neighbours_.wall(), wall_rest_, bodies, contact_law_, sums, monitors_);
  WallDiscForces<kEnergy, kMonitor>(p_, walls_, neighbours_.second_wall(), tube_rest_, bodies, contact_law_, sums,
                                    monitors_);
  if (tube_flat_) FlatColumnForces<kEnergy, kMonitor>(p_, FlatColumnsOf(scene_), contact_law_, sums, monitors_);
  const double vessel_z = body_z_[kVesselBody];
  const double vessel_vz = body_vz_[kVesselBody];
  if (scene_.vessel.walls == WallKind::kFlat) {
    FlatWallForces<kEnergy, kMonitor>(p_, scene_.vessel.width, vessel_z, vessel_vz, contact_law_, sums, monitors_);
  }
  if (scene_.plate.enabled) PlateForces<kEnergy, kMonitor>(p_, plan_.plate_k, vessel_z, vessel_vz, sums, monitors_);
  if (scene_.containment.enabled) {
    ContainmentForces<kEnergy>(p_, plan_.containment_k, scene_.vessel.width, sums, monitors_);
  }
  timer.Lap(Phase::kWalls);

  double gravity_energy = 0.0;
  if (scene_.gravity.enabled) gravity_energy = GravityForces<kEnergy>(p_, scene_.grains.sub_mass * scene_.gravity.g);
  if (drag_ != 0.0) DragForces<kEnergy>(p_, drag_, sums);
  wall_fz_ = sums.wall_fz;
  if constexpr (kEnergy) {
    energy_.elastic = sums.elastic;
    energy_.gravity = gravity_energy;
    if (have_power_) {
      energy_.dissipated += 0.5 * dt_ * (power_lost_ + sums.lost);
      energy_.wall_work += 0.5 * dt_ * (power_in_ + sums.gained);
    }
    power_lost_ = sums.lost;
    power_in_ = sums.gained;
    have_power_ = true;
    energy_.kinetic = KineticEnergy();
  }
  timer.Lap(Phase::kFields);
}

double World::KineticEnergy() const { return vibrobed::KineticEnergy(p_, scene_.grains.sub_mass); }

std::optional<Failure> World::CheckHealth() const {
  HealthLimits limits;
  limits.per_grain = per_grain_;
  limits.torn_strain = scene_.run.torn_strain;
  limits.width = scene_.vessel.width;
  limits.margin = std::max(scene_.grains.centre_radius, scene_.grains.disc_radius) * 4;
  limits.top = 20.0 * std::max(scene_.vessel.height, scene_.init.fill_height);
  return vibrobed::CheckHealth(p_, bonds_, limits, body_z_[kVesselBody], step_);
}

int World::CountTunnelling() const {
  if (per_grain_ == 1) return 0;
  return vibrobed::CountTunnelling(p_, neighbours_.mobile(), scene_.grains.centre_radius);
}

int World::CountBelowBottom() const { return vibrobed::CountBelowBottom(p_, body_z_[kVesselBody]); }

int World::CountFoldedGrains() const {
  if (per_grain_ != kPoeschelSubParticles) return 0;
  return vibrobed::CountFoldedGrains(p_, scene_.grains.centre_radius + scene_.grains.ring_radius);
}

int World::CountGrainsOutside() const {
  return vibrobed::CountGrainsOutside(p_, per_grain_, scene_.vessel.width, body_z_[kVesselBody]);
}

}  // namespace vibrobed
