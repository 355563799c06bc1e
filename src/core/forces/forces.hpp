// Force kernels, one per phase of the force evaluation (World::ComputeForces
// calls them in this order): internal springs, grain-grain contacts per pair
// class, grain-wall contacts (disc walls, flat walls, plate, containment) and
// the body fields (gravity, drag). Each reads positions x, z and the dashpot
// velocities vsx, vsz of the particle arrays and adds to fx, fz; the springs,
// being first, store.
//
// kEnergy: also sum the elastic energy, the dissipated power and the power
// the moving walls put in (ForceSums). kMonitor: also track the largest
// overlaps per pair class (ForceMonitors, docs/MODEL.md monitors).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "vibrobed/core/contact_law.hpp"
#include "vibrobed/core/neighbour_list.hpp"
#include "vibrobed/core/particles.hpp"
#include "vibrobed/core/world.hpp"

namespace vibrobed {

// Sums a force evaluation gathers besides the forces themselves, in the
// order the kernels run (the order is part of the bits).
struct ForceSums {
  double elastic = 0.0, lost = 0.0, gained = 0.0, wall_fz = 0.0;
};

// docs/MODEL.md: pairs closer than 1e-12 are skipped (no direction).
constexpr double kMinDistance2 = 1e-24;

// Internal springs of every five-disc grain (the fixed pattern of
// World::BuildBonds): four centre-ring springs of rest `arm`, four adjacent
// ring-ring springs of rest sqrt(2) arm, on the active lane path. Stores fx,
// fz; raises max_spring_strain.
template <bool kEnergy>
void BondForces(ParticleArrays& p, int grain_count, double arm, const SpringDashpot& law, ForceSums& sums,
                double& max_spring_strain);

// The listed pairs of one pair class (one rest length), as the pair kernels
// take them; `contact` is scratch for `count` indices (the pairs in contact).
struct PairBatch {
  const std::int32_t* i;
  const std::int32_t* j;
  std::size_t count;
  double rest;
  std::int32_t* contact;
};

// Grain-grain contacts of one pair class of `pairs` (one rest length), on the
// active lane path (include/vibrobed/core/lanes.hpp).
// `contact` is scratch for the pairs in contact; `max_overlap` the class's monitor.
template <bool kEnergy, bool kMonitor>
void PairForces(ParticleArrays& p, const PairList& pairs, int pair_class, double rest, const SpringDashpot& law,
                std::vector<std::int32_t>& contact, ForceSums& sums, double& max_overlap);

// Wall discs moving with their bodies. What a wall contact needs of the bodies.
struct BodyState {
  const double* z;   // lab offset per body
  const double* vz;  // vertical velocity per body
};
// Grain-wall disc contacts of one wall list; rest[c] per sub-particle kind c.
template <bool kEnergy, bool kMonitor>
void WallDiscForces(ParticleArrays& p, const WallDiscs& walls, const PairList& wall_pairs,
                    const std::array<double, 2>& rest, BodyState bodies, const SpringDashpot& law, ForceSums& sums,
                    ForceMonitors& monitors);

// Flat floor at the vessel's bottom line and flat side walls at 0 and width.
template <bool kEnergy, bool kMonitor>
void FlatWallForces(ParticleArrays& p, double width, double vessel_z, double vessel_vz, const SpringDashpot& law,
                    ForceSums& sums, ForceMonitors& monitors);

// The smooth tube's two flat columns (lab frame): centre lines at x[0], x[1]
// from z0 to z1, half-thickness radius.
struct FlatColumns {
  double x[2] = {0.0, 0.0};
  double z0 = 0.0, z1 = 0.0, radius = 0.0;
};
struct ColumnContactPoint {
  double nx = 0.0, nz = 0.0;  // unit vector from the sub-particle to the closest point of the centre line
  double px = 0.0, pz = 0.0;  // that closest point
  double stretch = 0.0;       // d - (r + radius) < 0
};
// Whether a sub-particle at (x, z) of radius r touches column c.
inline bool FlatColumnContact(const FlatColumns& columns, int c, double x, double z, double r,
                              ColumnContactPoint& out) {
  const double rest = r + columns.radius;
  const double dx = columns.x[c] - x;
  if (dx >= rest || -dx >= rest) return false;
  const double pz = z < columns.z0 ? columns.z0 : (z > columns.z1 ? columns.z1 : z);
  const double dz = pz - z;
  const double d2 = dx * dx + dz * dz;
  if (d2 >= rest * rest || d2 < kMinDistance2) return false;
  const double d = std::sqrt(d2);
  out = {dx / d, dz / d, columns.x[c], pz, d - rest};
  return true;
}

// The flat columns of a scene whose tube.walls is "flat".
inline FlatColumns FlatColumnsOf(const SceneDef& scene) {
  FlatColumns c;
  c.x[0] = scene.vessel.width / 2 - scene.tube.dc / 2;
  c.x[1] = scene.vessel.width / 2 + scene.tube.dc / 2;
  c.z0 = scene.tube.hs;
  c.z1 = scene.tube.hs + scene.tube.hc;
  c.radius = TubeDiscRadius(scene);
  return c;
}

// Contacts with the smooth tube's columns (at rest).
template <bool kEnergy, bool kMonitor>
void FlatColumnForces(ParticleArrays& p, const FlatColumns& columns, const SpringDashpot& law, ForceSums& sums,
                      ForceMonitors& monitors);

// Soft plate below the vessel's bottom line (linear spring kp).
template <bool kEnergy, bool kMonitor>
void PlateForces(ParticleArrays& p, double kp, double vessel_z, double vessel_vz, ForceSums& sums,
                 ForceMonitors& monitors);

// Side backstops outside [0, width] (linear spring kc); counts activations.
template <bool kEnergy>
void ContainmentForces(ParticleArrays& p, double kc, double width, ForceSums& sums, ForceMonitors& monitors);

// Uniform gravity on sub-particles of mass m; returns the potential energy sum m g z (kEnergy).
template <bool kEnergy>
double GravityForces(ParticleArrays& p, double weight);

// Linear drag -c v (preparation); its power goes to sums.lost.
template <bool kEnergy>
void DragForces(ParticleArrays& p, double drag, ForceSums& sums);

}  // namespace vibrobed
