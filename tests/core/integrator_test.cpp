// Velocity Verlet against the Gear predictor-corrector (docs/MODEL.md §5): both converge
// to the same trajectory through contacts as dt shrinks; the observed orders on
// a smooth problem.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "vibrobed/core/random.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

double MaxDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

std::vector<double> Positions(const World& world) {
  const ParticleArrays& p = world.particles();
  std::vector<double> s;
  for (std::size_t i = 0; i < p.size(); ++i) s.insert(s.end(), {p.x[i], p.z[i]});
  return s;
}

// Bouncing and colliding, no unstable equilibria: two discs stacked above a
// hollow of the bottom row fall, the lower one lands, the upper one hits it
// (damped c-c and c-v contacts, several rebounds); a third lands obliquely in
// another hollow and rocks; a fourth, outside the vessel, bounces on the
// plate. Run to t = 2T (T = 2 pi / 3) with n steps per period.
std::vector<double> BounceAndCollide(Integrator integrator, long n_per_period) {
  SceneDef s = scenes::Bare(4, GrainShape::kDisc);
  s.grains.disc_radius = 3.0;
  s.vessel.walls = WallKind::kDiscs;
  s.plate.enabled = true;
  s.gravity.enabled = true;
  s.run.integrator = integrator;
  s.run.dt = DrivePeriod(s) / static_cast<double>(n_per_period);
  World world(s);
  world.PlaceGrain(0, 31.5, 8.0, 0, 0.0, 0.0);
  world.PlaceGrain(1, 31.5, 16.0, 0, 0.0, -1.0);
  world.PlaceGrain(2, 58.5, 6.0, 0, -0.3, -2.0);
  world.PlaceGrain(3, 120.0, 3.0, 0, 0.0, 0.0);
  world.Refresh();
  world.Steps(2 * n_per_period);
  return Positions(world);
}

TEST(Integrators, VerletAndGearConvergeToTheSameBouncingTrajectory) {
  const std::vector<double> reference = BounceAndCollide(Integrator::kGear, 64000);
  const long ns[] = {2000, 4000, 8000, 16000};
  double ev[4], eg[4], gap[4];
  for (int k = 0; k < 4; ++k) {
    const std::vector<double> v = BounceAndCollide(Integrator::kVerlet, ns[k]);
    const std::vector<double> g = BounceAndCollide(Integrator::kGear, ns[k]);
    ev[k] = MaxDiff(v, reference);
    eg[k] = MaxDiff(g, reference);
    gap[k] = MaxDiff(v, g);
    std::printf("n/T %5ld (dt %.2e): positions |Verlet - ref| %.3e  |Gear - ref| %.3e  |Verlet - Gear| %.3e\n", ns[k],
                2 * std::numbers::pi / 3 / static_cast<double>(ns[k]), ev[k], eg[k], gap[k]);
    if (k > 0) {
      EXPECT_LT(ev[k], ev[k - 1]) << "Verlet, n " << ns[k];
      EXPECT_LT(eg[k], eg[k - 1]) << "Gear, n " << ns[k];
      EXPECT_LT(gap[k], gap[k - 1]) << "n " << ns[k];
    }
  }
  // Every contact start and end costs an O(dt) error whose coefficient depends
  // on where in a step it falls, so single halvings need not halve the error;
  // over three halvings (dt / 8) first order gives a factor 8 (measured 28-50).
  EXPECT_LT(ev[3], ev[0] / 8);
  EXPECT_LT(eg[3], eg[0] / 8);
  EXPECT_LT(gap[3], gap[0] / 8);
}

// A smooth problem: one free grain with a large internal deformation (0.1) and
// no internal velocity, so the initial jerk of an undamped grain is zero and
// Refresh's Gear start (r3 = r4 = 0) is consistent to O(dt^4).
std::vector<double> Vibrating(Integrator integrator, double gamma, long n_per_period) {
  SceneDef s = scenes::Bare(1, GrainShape::kPoeschel);
  s.contact.gamma = gamma;
  s.run.integrator = integrator;
  s.run.dt = DrivePeriod(s) / static_cast<double>(n_per_period);
  World world(s);
  world.PlaceGrain(0, 0.0, 0.0, 0.3, 0.1, 0.2);
  Random random(3);
  ParticleArrays& p = world.mutable_particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] += random.Uniform(-0.1, 0.1);
    p.z[i] += random.Uniform(-0.1, 0.1);
  }
  world.Refresh();
  world.Steps(n_per_period);
  return Positions(world);
}

TEST(Integrators, ObservedOrderOnASmoothProblem) {
  // Reference from Gear at n = 64000 (dt 3.3e-5): its error there is ~1e-15.
  const std::vector<double> reference = Vibrating(Integrator::kGear, 0.0, 64000);
  const long ns[] = {500, 1000, 2000, 4000};
  double errors[2][4];
  for (int k = 0; k < 4; ++k) {
    errors[0][k] = MaxDiff(Vibrating(Integrator::kVerlet, 0.0, ns[k]), reference);
    errors[1][k] = MaxDiff(Vibrating(Integrator::kGear, 0.0, ns[k]), reference);
  }
  for (int k = 1; k < 4; ++k) {
    const double pv = std::log2(errors[0][k - 1] / errors[0][k]);
    const double pg = std::log2(errors[1][k - 1] / errors[1][k]);
    std::printf("n/T %ld: Verlet err %.3e order %.2f   Gear err %.3e order %.2f\n", ns[k], errors[0][k], pv,
                errors[1][k], pg);
    // Velocity Verlet is second order: the asymptotic ratio is 4 (order 2 +- 0.1).
    EXPECT_NEAR(pv, 2.0, 0.1) << "n " << ns[k];
    // The 5-value Gear corrector is at least fourth order here (measured ~5).
    EXPECT_GT(pg, 4.0) << "n " << ns[k];
  }
  EXPECT_LT(errors[1][3], 1e-8);  // and far more accurate than Verlet at dt = 5e-4
}

}  // namespace
}  // namespace vibrobed
