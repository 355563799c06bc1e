// Time integration kernels over the particle arrays: velocity Verlet
// (kick-drift, kick) and the 5-value Gear predictor-corrector. World::Step
// calls them in order; they know nothing of forces or lists.
//
// Streaming kernels take their arrays as __restrict parameters: GCC honours
// restrict on parameters (not on local pointers) and then vectorises them.
#pragma once

#include <cstddef>

#include "vibrobed/core/particles.hpp"

namespace vibrobed {

// v += h f; x += dt v; v* = v + h f, for particle i (h = dt / 2m).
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

// Verlet first half for all particles: KickDriftAt over [0, n). The
// dashpots then see v* = v(t + dt/2) + dt/2 a(t).
void KickDrift(std::size_t n, double dt, double h, double* __restrict x, double* __restrict z, double* __restrict vx,
               double* __restrict vz, double* __restrict vsx, double* __restrict vsz, const double* __restrict fx,
               const double* __restrict fz);

// Verlet second half: v += h f.
void Kick(std::size_t n, double h, double* __restrict vx, double* __restrict vz, const double* __restrict fx,
          const double* __restrict fz);

// Gear predictor (Pascal triangle on the scaled derivatives); sets v* = v.
void GearPredict(double dt, ParticleArrays& p, GearArrays& gear);
// Gear corrector for second-order equations (Allen & Tildesley coefficients).
void GearCorrect(double dt, double inv_mass, ParticleArrays& p, GearArrays& gear);
// Gear start from the current forces: r2 = dt^2/2 a, higher derivatives zero.
void GearStart(double dt, double inv_mass, const ParticleArrays& p, GearArrays& gear);

// Sum of v^2 (times m/2: the kinetic energy).
double KineticEnergy(const ParticleArrays& p, double mass);

}  // namespace vibrobed
