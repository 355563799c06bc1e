// Small helpers shared by the core tests: scenes for single contacts, a
// Jacobi eigen-solver for the free-grain modes, momenta.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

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

// Eigenvalues of a symmetric matrix (row-major n x n), sorted ascending, and
// the eigenvectors (columns of *vectors, row-major) if asked: Eigen's
// self-adjoint solver (tridiagonalisation and implicit QL).
inline std::vector<double> SymmetricEigen(const std::vector<double>& a, int n, std::vector<double>* vectors = nullptr) {
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> m(a.data(), n, n);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(
      m, vectors != nullptr ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
  std::vector<double> values(solver.eigenvalues().data(), solver.eigenvalues().data() + n);
  if (vectors != nullptr) {
    vectors->assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0);
    for (int row = 0; row < n; ++row) {
      for (int col = 0; col < n; ++col)
        (*vectors)[static_cast<std::size_t>(row * n + col)] = solver.eigenvectors()(row, col);
    }
  }
  return values;
}

// The paper's case, shrunk: 30 grains, 3 time units of settling, 2 periods,
// energy measured (shared by the determinism and golden-hash tests).
inline SceneDef SmallPaperCase(std::uint64_t seed, Integrator integrator = Integrator::kVerlet) {
  SceneDef s = scenes::Maeno1995(6.0, 4.0, 24.0);
  s.grains.count = 30;
  s.init.drag_time = 2.0;
  s.init.free_settle_time = 1.0;
  s.run.periods = 2;
  s.run.transient_periods = 1;
  s.run.seed = seed;
  s.run.integrator = integrator;
  s.measure.energy = true;
  return s;
}

}  // namespace vibrobed::testing
