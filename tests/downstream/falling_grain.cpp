// Downstream use of vibrobed::core: a scene built in code (one composite
// grain in empty space under gravity, no walls), a few hundred steps of the
// World, and two real properties checked against their exact values:
//  - the centre of mass falls as z0 - g t^2 / 2 (velocity Verlet is exact for a
//    constant force, and the grain's internal springs stay at rest length);
//  - the mechanical energy (kinetic + m g z) is conserved to rounding.
// Exit 0 when both hold, 1 (with the numbers) otherwise.
#include <cmath>
#include <cstdio>

#include "vibrobed/core/scene_def.hpp"
#include "vibrobed/core/world.hpp"

namespace {

struct Centre {
  double z = 0.0, vz = 0.0;
};

Centre CentreOfMass(const vibrobed::World& world) {
  const vibrobed::ParticleArrays& p = world.particles();
  Centre c;
  for (std::size_t i = 0; i < p.size(); ++i) {
    c.z += p.z[i];
    c.vz += p.vz[i];
  }
  c.z /= static_cast<double>(p.size());
  c.vz /= static_cast<double>(p.size());
  return c;
}

}  // namespace

int main() {
  vibrobed::SceneDef scene;  // the defaults, less the vessel and the drive
  scene.name = "falling_grain";
  scene.grains.count = 1;
  scene.grains.shape = vibrobed::GrainShape::kPoeschel;
  scene.vessel.walls = vibrobed::WallKind::kNone;
  scene.drive.enabled = false;
  scene.plate.enabled = false;
  scene.containment.enabled = false;
  scene.gravity.enabled = true;
  const double g = scene.gravity.g;
  const double mass = 5.0 * scene.grains.sub_mass;
  vibrobed::World world(scene);
  const double z0 = 200.0;
  world.PlaceGrain(0, 45.0, z0, 0.3, 0.0, 0.0);
  world.Refresh();
  const double t0 = world.time();
  const Centre start = CentreOfMass(world);
  const double e0 = world.KineticEnergy() + mass * g * start.z;

  world.Steps(500);
  if (world.failure()) {
    std::printf("falling_grain: the world failed: %s\n", world.failure()->reason.c_str());
    return 1;
  }
  const double t = world.time() - t0;
  const Centre end = CentreOfMass(world);
  const double z_exact = start.z - 0.5 * g * t * t;
  const double vz_exact = -g * t;
  const double e1 = world.KineticEnergy() + mass * g * end.z;
  std::printf(
      "falling_grain: %ld steps, t = %.6f: z = %.12f (exact %.12f), vz = %.12f (exact %.12f), "
      "energy %.12f -> %.12f\n",
      world.step_count(), t, end.z, z_exact, end.vz, vz_exact, e0, e1);
  const bool fell = t > 0.1 && std::abs(end.z - z_exact) < 1e-9 * z0 && std::abs(end.vz - vz_exact) < 1e-9 * g * t;
  const bool conserved = std::abs(e1 - e0) < 1e-9 * std::abs(e0);
  return fell && conserved ? 0 : 1;
}
