// Energy accounting (docs/MODEL.md §8): conservation without damping, the budget
// E + dissipated - wall work with damping and with the vessel vibrating.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/random.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

// Six Poeschel grains in a narrow disc-walled vessel (Dv = 30) with gravity,
// plate and containment: they fall, hit the bottom, the walls and each other.
SceneDef SmallBed(double gamma, bool vibrate, Integrator integrator = Integrator::kVerlet) {
  SceneDef s;
  s.name = "small_bed";
  s.grains.count = 6;
  s.vessel.width = 30.0;
  s.vessel.height = 60.0;
  s.contact.gamma = gamma;
  s.drive.enabled = vibrate;
  s.drive.gamma = 5.0;
  s.drive.omega = 3.0;
  s.run.integrator = integrator;
  s.measure.energy = true;
  return s;
}

void PlaceSmallBed(World& world, std::uint64_t seed, double speed) {
  Random random(seed);
  for (int g = 0; g < world.grain_count(); ++g) {
    const double x = (g % 2 == 0) ? 10.0 : 20.0;
    const double z = 9.0 + 9.5 * (g / 2);
    world.PlaceGrain(g, x, z, random.Uniform(0.0, 6.28), random.Uniform(-speed, speed), random.Uniform(-speed, speed));
  }
  // Add internal vibration: jiggle every sub-particle a little.
  ParticleArrays& p = world.mutable_particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] += random.Uniform(-0.3, 0.3);
    p.vz[i] += random.Uniform(-0.3, 0.3);
  }
  world.Refresh();
}

// Largest excursion of a conserved quantity over a run, with the scales to judge it by.
struct Drift {
  double max_abs = 0.0;          // max |X(t) - X(0)|
  double e0 = 0.0;               // Total() at t = 0
  double turnover = 0.0;         // max(KE + elastic) over the run
  double dissipated = 0.0;       // at the end
  double wall_work = 0.0;        // at the end
  long contacts_seen = 0;        // steps with a wall or plate force
  long grain_contacts_seen = 0;  // sampled every 50 steps: some grain-grain overlap
};

int GrainContacts(const World& world) {
  const ParticleArrays& p = world.particles();
  const PairList& pairs = world.neighbours().mobile();
  int count = 0;
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const int i = pairs.i[q], j = pairs.j[q];
    if (std::hypot(p.x[j] - p.x[i], p.z[j] - p.z[i]) < p.radius[i] + p.radius[j]) ++count;
  }
  return count;
}

template <typename Quantity>
Drift Track(World& world, long steps, Quantity quantity) {
  Drift d;
  d.e0 = world.energy().Total();
  const double q0 = quantity(world.energy());
  for (long n = 0; n < steps; ++n) {
    world.Step();
    const EnergyAccount& e = world.energy();
    d.max_abs = std::max(d.max_abs, std::abs(quantity(e) - q0));
    d.turnover = std::max(d.turnover, e.kinetic + e.elastic);
    if (world.wall_vertical_force() != 0.0) ++d.contacts_seen;
    if (n % 50 == 0 && GrainContacts(world) > 0) ++d.grain_contacts_seen;
  }
  d.dissipated = world.energy().dissipated;
  d.wall_work = world.energy().wall_work;
  return d;
}

TEST(Energy, ConservedWithoutDampingVesselAtRest) {
  for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
    World world(SmallBed(0.0, false, integrator));
    PlaceSmallBed(world, 7, 2.0);
    const Drift d = Track(world, 100000, [](const EnergyAccount& e) { return e.Total(); });
    std::printf(
        "[%s] gamma 0, 1e5 steps: E0 %.3f, max |E - E0| %.3e (rel. %.2e, rel. to KE+elastic %.3f: %.2e), "
        "dissipated %.1e, wall steps %ld, grain-contact samples %ld\n",
        integrator == Integrator::kVerlet ? "Verlet" : "Gear", d.e0, d.max_abs, d.max_abs / std::abs(d.e0), d.turnover,
        d.max_abs / d.turnover, d.dissipated, d.contacts_seen, d.grain_contacts_seen);
    EXPECT_GT(d.contacts_seen, 1000) << "the bed must actually collide with the vessel";
    EXPECT_GT(d.grain_contacts_seen, 20) << "the grains must collide with each other";
    EXPECT_EQ(d.dissipated, 0.0);  // gamma = 0: no dashpot anywhere
    // docs/MODEL.md §8: relative energy error < 1e-3 over 1e5 steps.
    EXPECT_LT(d.max_abs / std::abs(d.e0), 1e-3);
  }
}

TEST(Energy, BudgetWithDampingVesselAtRest) {
  for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
    World world(SmallBed(2.0, false, integrator));
    PlaceSmallBed(world, 7, 2.0);
    const Drift d = Track(world, 100000, [](const EnergyAccount& e) { return e.Budget(); });
    std::printf(
        "[%s] gamma 2, 1e5 steps: E0 %.3f, dissipated %.3f, max |B - B0| %.3e (rel. to E0 %.2e, "
        "to dissipated %.2e), grain-contact samples %ld\n",
        integrator == Integrator::kVerlet ? "Verlet" : "Gear", d.e0, d.dissipated, d.max_abs,
        d.max_abs / std::abs(d.e0), d.max_abs / d.dissipated, d.grain_contacts_seen);
    EXPECT_GT(d.dissipated, 1000.0) << "the test needs substantial dissipation";
    EXPECT_EQ(d.wall_work, 0.0);  // the vessel is at rest
    // Same bound as the undamped case (1e-3 of E0); the budget adds the trapezoidal
    // integral of the dashpot power, whose O(dt^2) error is far below that.
    EXPECT_LT(d.max_abs / std::abs(d.e0), 1e-3);
    EXPECT_LT(d.max_abs / d.dissipated, 1e-3);
  }
}

TEST(Energy, BudgetVibrated) {
  for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
    World world(SmallBed(2.0, true, integrator));
    world.SetVesselMotion(CaseDrive(world));
    world.SetTime(0.0);
    PlaceSmallBed(world, 7, 2.0);
    const Drift d = Track(world, 100000, [](const EnergyAccount& e) { return e.Budget(); });
    std::printf(
        "[%s] vibrated G5 w3, 1e5 steps: E0 %.3f, dissipated %.3f, wall work %.3f, max |B - B0| %.3e "
        "(rel. to E0 %.2e, to wall work %.2e)\n",
        integrator == Integrator::kVerlet ? "Verlet" : "Gear", d.e0, d.dissipated, d.wall_work, d.max_abs,
        d.max_abs / std::abs(d.e0), d.max_abs / d.wall_work);
    EXPECT_GT(d.wall_work, 1000.0) << "the vessel must feed the bed";
    // Measured 4.8e-4 (Verlet) and 4.5e-5 (Gear) of the wall work: Verlet's
    // residual is a steady O(dt^2) drift (see VerletBudgetResidualIsSecondOrder)
    // proportional to the energy turned over; 1e-3 leaves a factor 2.
    EXPECT_LT(d.max_abs / d.wall_work, 1e-3);
  }
}

// The budget residual is a discretisation error, not a missing term: for
// Verlet it is second order (the dashpots see a predicted velocity with an
// O(dt^2) error and the powers are integrated by the trapezoidal rule).
// Measured drifts over 20 time units fall 3.9-4.4 fold per halving of dt.
TEST(Energy, VerletBudgetResidualIsSecondOrder) {
  for (bool vibrate : {false, true}) {
    double drift[2];
    const double dts[2] = {1e-3, 5e-4};
    for (int k = 0; k < 2; ++k) {
      SceneDef s = SmallBed(2.0, vibrate);
      s.run.dt = dts[k];
      World world(s);
      world.SetVesselMotion(CaseDrive(world));
      world.SetTime(0.0);
      PlaceSmallBed(world, 7, 2.0);
      drift[k] =
          Track(world, std::lround(20.0 / world.dt()), [](const EnergyAccount& e) { return e.Budget(); }).max_abs;
    }
    std::printf("%s: budget drift %.3e at dt 1e-3, %.3e at dt 5e-4 (ratio %.2f)\n", vibrate ? "vibrated" : "at rest",
                drift[0], drift[1], drift[0] / drift[1]);
    // A missing or double-counted power term would not shrink with dt at all;
    // first order would give 2. Require clearly more than first order.
    EXPECT_GT(drift[0] / drift[1], 2.8) << (vibrate ? "vibrated" : "at rest");
  }
}

}  // namespace
}  // namespace vibrobed
