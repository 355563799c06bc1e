#include "integrate.hpp"

namespace vibrobed {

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

void GearPredict(double dt, ParticleArrays& p, GearArrays& gear) {
  const std::size_t n = p.size();
  const double inv_dt = 1.0 / dt;
  for (std::size_t i = 0; i < n; ++i) {
    double& r2x = gear.r2x[i];
    double& r3x = gear.r3x[i];
    const double r4x = gear.r4x[i];
    p.x[i] += dt * p.vx[i] + r2x + r3x + r4x;
    p.vx[i] += (2 * r2x + 3 * r3x + 4 * r4x) * inv_dt;
    r2x += 3 * r3x + 6 * r4x;
    r3x += 4 * r4x;
    double& r2z = gear.r2z[i];
    double& r3z = gear.r3z[i];
    const double r4z = gear.r4z[i];
    p.z[i] += dt * p.vz[i] + r2z + r3z + r4z;
    p.vz[i] += (2 * r2z + 3 * r3z + 4 * r4z) * inv_dt;
    r2z += 3 * r3z + 6 * r4z;
    r3z += 4 * r4z;
    p.vsx[i] = p.vx[i];
    p.vsz[i] = p.vz[i];
  }
}

void GearCorrect(double dt, double inv_mass, ParticleArrays& p, GearArrays& gear) {
  constexpr double c0 = 19.0 / 120.0, c1 = 3.0 / 4.0, c3 = 1.0 / 2.0, c4 = 1.0 / 12.0;
  const std::size_t n = p.size();
  const double h = 0.5 * dt * dt * inv_mass;
  const double inv_dt = 1.0 / dt;
  for (std::size_t i = 0; i < n; ++i) {
    const double ex = h * p.fx[i] - gear.r2x[i];
    p.x[i] += c0 * ex;
    p.vx[i] += c1 * ex * inv_dt;
    gear.r2x[i] += ex;
    gear.r3x[i] += c3 * ex;
    gear.r4x[i] += c4 * ex;
    const double ez = h * p.fz[i] - gear.r2z[i];
    p.z[i] += c0 * ez;
    p.vz[i] += c1 * ez * inv_dt;
    gear.r2z[i] += ez;
    gear.r3z[i] += c3 * ez;
    gear.r4z[i] += c4 * ez;
  }
}

void GearStart(double dt, double inv_mass, const ParticleArrays& p, GearArrays& gear) {
  const double h = 0.5 * dt * dt * inv_mass;
  for (std::size_t i = 0; i < p.size(); ++i) {
    gear.r2x[i] = h * p.fx[i];
    gear.r2z[i] = h * p.fz[i];
    gear.r3x[i] = gear.r3z[i] = gear.r4x[i] = gear.r4z[i] = 0.0;
  }
}

double KineticEnergy(const ParticleArrays& p, double mass) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += p.vx[i] * p.vx[i] + p.vz[i] * p.vz[i];
  return 0.5 * mass * sum;
}

}  // namespace vibrobed
