// Small helpers shared by the core tests: scenes for single contacts, a
// Jacobi eigen-solver for the free-grain modes, momenta.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "vibrobed/core/world.hpp"

namespace vibrobed::testing {

// Total linear momentum (px, pz) of all mobile sub-particles.
inline std::pair<double, double> LinearMomentum(const World& world) {
  const ParticleArrays& p = world.particles();
  const double m = world.scene().grains.sub_mass;
  double px = 0.0, pz = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    px += m * p.vx[i];
    pz += m * p.vz[i];
  }
  return {px, pz};
}

// Angular momentum about the origin, sum of m (x vz - z vx).
inline double AngularMomentum(const World& world) {
  const ParticleArrays& p = world.particles();
  const double m = world.scene().grains.sub_mass;
  double l = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) l += m * (p.x[i] * p.vz[i] - p.z[i] * p.vx[i]);
  return l;
}

// Eigenvalues of a symmetric matrix (row-major n x n) by cyclic Jacobi
// rotations; eigenvectors (columns of v, row-major) if asked. Sorted ascending.
inline std::vector<double> SymmetricEigen(std::vector<double> a, int n, std::vector<double>* vectors = nullptr) {
  std::vector<double> v(static_cast<std::size_t>(n * n), 0.0);
  for (int i = 0; i < n; ++i) v[i * n + i] = 1.0;
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0.0;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) off += a[p * n + q] * a[p * n + q];
    if (off < 1e-30) break;
    for (int p = 0; p < n; ++p) {
      for (int q = p + 1; q < n; ++q) {
        const double apq = a[p * n + q];
        if (std::abs(apq) < 1e-300) continue;
        const double theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < n; ++k) {  // columns p, q
          const double akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; ++k) {  // rows p, q
          const double apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
        for (int k = 0; k < n; ++k) {
          const double vkp = v[k * n + p], vkq = v[k * n + q];
          v[k * n + p] = c * vkp - s * vkq;
          v[k * n + q] = s * vkp + c * vkq;
        }
      }
    }
  }
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int x, int y) { return a[x * n + x] < a[y * n + y]; });
  std::vector<double> values(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) values[i] = a[order[i] * n + order[i]];
  if (vectors) {
    vectors->assign(static_cast<std::size_t>(n * n), 0.0);
    for (int col = 0; col < n; ++col)
      for (int k = 0; k < n; ++k) (*vectors)[k * n + col] = v[k * n + order[col]];
  }
  return values;
}

}  // namespace vibrobed::testing
