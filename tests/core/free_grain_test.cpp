// One free Poeschel grain (docs/MODEL.md §1, 8): normal modes of the spring frame, the
// stiffness-proportional damping of the dashpots, momentum conservation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "core_test_util.hpp"
#include "vibrobed/core/random.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

using testing::AngularMomentum;
using testing::LinearMomentum;
using testing::SymmetricEigen;

constexpr int kDof = 10;  // 5 sub-particles x (x, z)

double& Coord(ParticleArrays& p, int a) { return a % 2 == 0 ? p.x[a / 2] : p.z[a / 2]; }
double& Vel(ParticleArrays& p, int a) { return a % 2 == 0 ? p.vx[a / 2] : p.vz[a / 2]; }
double Force(const ParticleArrays& p, int a) { return a % 2 == 0 ? p.fx[a / 2] : p.fz[a / 2]; }

SceneDef OneGrain(double gamma) {
  SceneDef s = scenes::Bare(1, GrainShape::kPoeschel);
  s.contact.gamma = gamma;
  return s;
}

// K_ab = -dF_a / dq_b by central differences of World forces around the
// reference shape (theta = 0.3); D_ab = -dF_a / dv_b likewise (exactly linear).
void Matrices(double gamma, std::vector<double>& k_matrix, std::vector<double>& d_matrix) {
  World world(OneGrain(gamma));
  world.PlaceGrain(0, 1.0, 2.0, 0.3, 0.0, 0.0);
  ParticleArrays& p = world.mutable_particles();
  const double h = 1e-6;
  k_matrix.assign(kDof * kDof, 0.0);
  d_matrix.assign(kDof * kDof, 0.0);
  for (int b = 0; b < kDof; ++b) {
    std::vector<double> plus(kDof), minus(kDof);
    for (double sign : {1.0, -1.0}) {
      Coord(p, b) += sign * h;
      world.Refresh();
      for (int a = 0; a < kDof; ++a) (sign > 0 ? plus : minus)[a] = Force(p, a);
      Coord(p, b) -= sign * h;
    }
    for (int a = 0; a < kDof; ++a) k_matrix[a * kDof + b] = -(plus[a] - minus[a]) / (2 * h);
    Vel(p, b) = 1.0;
    world.Refresh();
    for (int a = 0; a < kDof; ++a) d_matrix[a * kDof + b] = -Force(p, a);
    Vel(p, b) = 0.0;
  }
}

// docs/MODEL.md §8: omega^2 / k = {1, (5 - sqrt5)/2, 2, 3, (5 + sqrt5)/2}; with the
// square frame's multiplicities (the golden-ratio pair is doubly degenerate:
// 7 internal modes) and 3 zero modes.
std::vector<double> ExpectedEigenvalues() {
  const double s5 = std::sqrt(5.0);
  std::vector<double> v = {0, 0, 0, 1, (5 - s5) / 2, (5 - s5) / 2, 2, 3, (5 + s5) / 2, (5 + s5) / 2};
  std::sort(v.begin(), v.end());
  for (double& x : v) x *= 600.0;
  return v;
}

TEST(FreeGrain, StiffnessMatrixHasSpecModes) {
  std::vector<double> k_matrix, d_matrix;
  Matrices(0.0, k_matrix, d_matrix);
  double asym = 0.0;
  for (int a = 0; a < kDof; ++a)
    for (int b = 0; b < kDof; ++b) asym = std::max(asym, std::abs(k_matrix[a * kDof + b] - k_matrix[b * kDof + a]));
  // Central differences at a force-free state: truncation O(h^2 k) ~ 1e-9, round-off
  // ~ eps |x| k / h ~ 1e-6; 1e-4 of k = 600 is far above both.
  EXPECT_LT(asym, 0.06);
  const std::vector<double> values = SymmetricEigen(k_matrix, kDof);
  const std::vector<double> expected = ExpectedEigenvalues();
  for (int i = 0; i < kDof; ++i) {
    std::printf("mode %d: omega^2 / k = %.6f  omega = %.4f  (expected %.6f)\n", i, values[i] / 600.0,
                std::sqrt(std::max(0.0, values[i])), expected[i] / 600.0);
    EXPECT_NEAR(values[i], expected[i], 0.06) << "mode " << i;
  }
}

// With gamma = 2 the dashpots give D = (gamma / k) K exactly (same k and gamma on
// every spring), so each mode decays at gamma omega^2 / (2k) = omega^2 / 600.
TEST(FreeGrain, DampingIsStiffnessProportional) {
  std::vector<double> k_matrix, d_matrix;
  Matrices(2.0, k_matrix, d_matrix);
  double worst = 0.0;
  for (int a = 0; a < kDof * kDof; ++a) worst = std::max(worst, std::abs(d_matrix[a] - 2.0 / 600.0 * k_matrix[a]));
  // D is evaluated exactly (the force is linear in v); K carries the FD error ~1e-6.
  EXPECT_LT(worst, 1e-6);
  std::vector<double> modes;
  const std::vector<double> values = SymmetricEigen(k_matrix, kDof, &modes);
  for (int m = 3; m < kDof; ++m) {
    double rate = 0.0;  // phi^T D phi / 2 for a unit mode vector
    for (int a = 0; a < kDof; ++a)
      for (int b = 0; b < kDof; ++b) rate += 0.5 * modes[a * kDof + m] * d_matrix[a * kDof + b] * modes[b * kDof + m];
    EXPECT_NEAR(rate, values[m] / 600.0, 1e-6) << "mode " << m;
  }
}

struct ModeRun {
  double omega = 0.0;  // from the zero crossings of the modal coordinate
  double rate = 0.0;   // amplitude decay rate from the successive extrema
};

// Excites mode m (eigenvector of K) with amplitude 1e-4 and integrates.
ModeRun RunMode(int m, double gamma, Integrator integrator) {
  std::vector<double> k_matrix, d_matrix, modes;
  Matrices(0.0, k_matrix, d_matrix);
  SymmetricEigen(k_matrix, kDof, &modes);
  SceneDef s = OneGrain(gamma);
  s.run.integrator = integrator;
  World world(s);
  world.PlaceGrain(0, 1.0, 2.0, 0.3, 0.0, 0.0);
  ParticleArrays& p = world.mutable_particles();
  std::vector<double> q0(kDof);
  for (int a = 0; a < kDof; ++a) q0[a] = Coord(p, a);
  const double amplitude = 1e-4;
  for (int a = 0; a < kDof; ++a) Coord(p, a) += amplitude * modes[a * kDof + m];
  world.Refresh();
  auto modal = [&]() {
    double q = 0.0;
    for (int a = 0; a < kDof; ++a) q += (Coord(p, a) - q0[a]) * modes[a * kDof + m];
    return q;
  };
  std::vector<double> crossings, extrema_t, extrema_v;
  double q_prev2 = 0.0, q_prev = modal(), t_prev = world.time();
  const long steps = std::lround(3.0 / world.dt());
  for (long n = 0; n < steps; ++n) {
    world.Step();
    const double q = modal();
    if ((q_prev < 0.0) != (q < 0.0)) crossings.push_back(t_prev + world.dt() * q_prev / (q_prev - q));
    if (n > 0 && std::abs(q_prev) > std::abs(q_prev2) && std::abs(q_prev) >= std::abs(q)) {
      // Parabola through the three samples for the extremum value.
      const double a = 0.5 * (q_prev2 + q) - q_prev, b = 0.5 * (q - q_prev2);
      const double x = -b / (2 * a);
      extrema_t.push_back(t_prev + x * world.dt());
      extrema_v.push_back(std::log(std::abs(q_prev + b * x + a * x * x)));
    }
    q_prev2 = q_prev;
    q_prev = q;
    t_prev = world.time();
  }
  ModeRun r;
  r.omega = std::numbers::pi * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
  // Least-squares slope of log |extremum| against time.
  const std::size_t n = extrema_t.size();
  double st = 0, sv = 0, stt = 0, stv = 0;
  for (std::size_t k = 0; k < n; ++k) {
    st += extrema_t[k];
    sv += extrema_v[k];
    stt += extrema_t[k] * extrema_t[k];
    stv += extrema_t[k] * extrema_v[k];
  }
  const double count = static_cast<double>(n);
  r.rate = -(count * stv - st * sv) / (count * stt - st * st);
  return r;
}

TEST(FreeGrain, ModeFrequenciesAndDecayFromTrajectory) {
  const std::vector<double> expected = ExpectedEigenvalues();
  for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
    for (int m = 3; m < kDof; ++m) {
      const ModeRun undamped = RunMode(m, 0.0, integrator);
      const ModeRun damped = RunMode(m, 2.0, integrator);
      const double omega = std::sqrt(expected[m]);
      const double rate = expected[m] / 600.0;
      // Damped frequency sqrt(omega^2 - rate^2).
      const double omega_d = std::sqrt(omega * omega - rate * rate);
      std::printf(
          "[%s] mode %d: omega %.4f (expected %.4f), damped omega %.4f (%.4f), decay %.4f (%.4f), undamped decay "
          "%.1e\n",
          integrator == Integrator::kVerlet ? "Verlet" : "Gear", m, undamped.omega, omega, damped.omega, omega_d,
          damped.rate, rate, undamped.rate);
      // Verlet's phase error (omega dt)^2 / 24 < 1e-4 at omega < 47, dt = 1e-3;
      // zero-crossing interpolation over 3 time units adds ~1e-6.
      EXPECT_NEAR(undamped.omega / omega, 1.0, 3e-4) << "mode " << m;
      EXPECT_NEAR(damped.omega / omega_d, 1.0, 3e-4) << "mode " << m;
      // The decay rate from the extrema: the predicted-velocity dashpot errs by
      // O((omega dt)^2) ~ 2.2e-3 at omega = 46.6 (measured 1.1e-3); without damping it is 0.
      EXPECT_NEAR(damped.rate / rate, 1.0, 3e-3) << "mode " << m;
      EXPECT_LT(std::abs(undamped.rate), 1e-3) << "mode " << m;
    }
  }
}

// Sets every sub-particle velocity to a rigid rotation about the centre plus
// a random jiggle (internal vibration), on top of a translation.
void Tumble(World& world, int grain, double spin, double vx, double vz, Random& random) {
  ParticleArrays& p = world.mutable_particles();
  const int base = grain * world.per_grain();
  const double cx = p.x[base], cz = p.z[base];
  for (int s = 0; s < world.per_grain(); ++s) {
    const int i = base + s;
    p.vx[i] = vx - spin * (p.z[i] - cz) + random.Uniform(-0.5, 0.5);
    p.vz[i] = vz + spin * (p.x[i] - cx) + random.Uniform(-0.5, 0.5);
  }
}

// Central pair forces: Verlet conserves P and L exactly (each kick adds
// sum x_i x f_i = 0, each drift keeps x x v); only round-off remains.
TEST(FreeGrain, TumblingGrainConservesMomenta) {
  World world(OneGrain(2.0));
  world.PlaceGrain(0, 3.0, -2.0, 0.7, 0.0, 0.0);
  Random random(11);
  Tumble(world, 0, 5.0, 0.4, -0.3, random);
  world.Refresh();
  const auto [px0, pz0] = LinearMomentum(world);
  const double l0 = AngularMomentum(world);
  const double ke0 = world.KineticEnergy();
  double worst_p = 0.0, worst_l = 0.0;
  for (int n = 0; n < 20000; ++n) {
    world.Step();
    const auto [px, pz] = LinearMomentum(world);
    worst_p = std::max({worst_p, std::abs(px - px0), std::abs(pz - pz0)});
    worst_l = std::max(worst_l, std::abs(AngularMomentum(world) - l0));
  }
  std::printf("tumbling grain: L0 %.6f, max |dP| %.2e, max |dL| %.2e, KE %.3f -> %.3f\n", l0, worst_p, worst_l, ke0,
              world.KineticEnergy());
  // Most of KE0 is the rigid rotation, which the dashpots cannot remove; the
  // jiggle and the centrifugal stretching (~3%) are damped out.
  EXPECT_LT(world.KineticEnergy(), 0.99 * ke0) << "internal vibration must have been damped";
  // Round-off: sums of ~10 terms of size ~10 per step, random-walking over 2e4 steps: ~1e-12.
  EXPECT_LT(worst_p, 1e-11);
  EXPECT_LT(worst_l, 1e-10 * std::abs(l0));
}

TEST(FreeGrain, CollidingGrainsConserveMomenta) {
  for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
    SceneDef s = scenes::Bare(2, GrainShape::kPoeschel);
    s.run.integrator = integrator;
    World world(s);
    world.PlaceGrain(0, 0.0, 0.0, 0.2, 0.0, 0.0);
    world.PlaceGrain(1, 10.0, 2.5, 1.1, 0.0, 0.0);
    Random random(5);
    Tumble(world, 0, 2.0, 3.0, 0.2, random);
    Tumble(world, 1, -1.0, -3.0, -0.1, random);
    world.Refresh();
    const auto [px0, pz0] = LinearMomentum(world);
    const double l0 = AngularMomentum(world);
    const double vx0 = world.particles().vx[0];
    double worst_p = 0.0, worst_l = 0.0;
    int contact_steps = 0;
    for (int n = 0; n < 3000; ++n) {
      world.Step();
      const auto [px, pz] = LinearMomentum(world);
      worst_p = std::max({worst_p, std::abs(px - px0), std::abs(pz - pz0)});
      worst_l = std::max(worst_l, std::abs(AngularMomentum(world) - l0));
      const ParticleArrays& p = world.particles();
      for (int i = 0; i < 5; ++i)
        for (int j = 5; j < 10; ++j)
          if (std::hypot(p.x[j] - p.x[i], p.z[j] - p.z[i]) < p.radius[i] + p.radius[j]) {
            ++contact_steps;
            i = 5;
            break;
          }
    }
    const bool verlet = integrator == Integrator::kVerlet;
    std::printf(
        "[%s] colliding grains: contact steps %d, vx of centre 0: %.3f -> %.3f, max |dP| %.2e, max |dL| %.2e "
        "(L0 %.3f)\n",
        verlet ? "Verlet" : "Gear", contact_steps, vx0, world.particles().vx[0], worst_p, worst_l, l0);
    EXPECT_GT(contact_steps, 50) << "the grains must collide";
    EXPECT_LT(world.particles().vx[0], 0.5 * vx0) << "the collision must change the motion";
    // Both integrators update P linearly from pairwise-antisymmetric forces: exact to round-off.
    EXPECT_LT(worst_p, 1e-11);
    // Only Verlet keeps L exactly (Gear's predictor is not a sequence of kicks and drifts).
    if (verlet) {
      EXPECT_LT(worst_l, 1e-10 * std::abs(l0));
    }
  }
}

}  // namespace
}  // namespace vibrobed
