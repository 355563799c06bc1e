#include "vibrobed/core/initial_state.hpp"

#include <cmath>
#include <numbers>

#include "vibrobed/core/random.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/world.hpp"

namespace vibrobed {
namespace {

bool SiteIsClear(const World& world, double x, double z) {
  const WallDiscs& walls = world.walls();
  const double clearance2 = world.scene().init.clearance * world.scene().init.clearance;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Body body = static_cast<Body>(walls.body[w]);
    if (!world.body_active(body)) continue;
    const double dx = walls.x[w] - x, dz = walls.z[w] + world.BodyOffset(body) - z;
    if (dx * dx + dz * dz < clearance2) return false;
  }
  if (world.scene().vessel.walls == WallKind::kFlat) {
    const double r = world.scene().grains.disc_radius;
    if (x < r || x > world.scene().vessel.width - r) return false;
  }
  return true;
}

VesselMotion PreshakeDrive(const SceneDef& scene, double t0) {
  VesselMotion m;
  m.omega = scene.init.preshake_omega;
  m.amplitude = AmplitudeFor(scene.init.preshake_gamma, scene.gravity.g, m.omega);
  const double period = 2 * std::numbers::pi / m.omega;
  m.t0 = t0;
  m.ramp_up = period;
  m.ramp_down = period;
  m.t_end = t0 + scene.init.preshake_periods * period;
  return m;
}

}  // namespace

void PlaceGrainsOnLattice(World& world, std::uint64_t seed) {
  const SceneDef& scene = world.scene();
  const InitDef& init = scene.init;
  Random random(seed);
  const int count = world.grain_count();
  const double width = scene.vessel.width;
  // Random orientation and velocity per grain, drawn in placement order.
  auto place = [&](int grain, double x, double z) {
    const double theta = random.Uniform(0.0, 2 * std::numbers::pi);
    const double speed = init.max_speed * random.Uniform();
    const double dir = random.Uniform(0.0, 2 * std::numbers::pi);
    world.PlaceGrain(grain, x, z, theta, speed * std::cos(dir), speed * std::sin(dir));
  };
  if (init.lattice_rows > 0) {
    const int cols = (count + init.lattice_rows - 1) / init.lattice_rows;
    const double sx = width / cols;
    for (int k = 0; k < count; ++k) {
      const int row = k / cols;  // whole rows of cols grains
      place(k, (k % cols + 0.5) * sx, init.lattice_z0 + row * init.lattice_spacing);
    }
    return;
  }
  const double a = init.lattice_spacing;
  const int cols = static_cast<int>(std::floor(width / a));
  int placed = 0;
  for (int row = 0; placed < count; ++row) {
    const double z = init.lattice_z0 + row * a;
    if (z > init.fill_height) {
      throw InitialStateError("cannot place " + std::to_string(count) + " grains below the fill height " +
                              std::to_string(init.fill_height) + " (placed " + std::to_string(placed) + ")");
    }
    for (int c = 0; c < cols && placed < count; ++c) {
      const double x = width / 2 + (c - 0.5 * (cols - 1)) * a;
      if (SiteIsClear(world, x, z)) place(placed++, x, z);
    }
  }
}

VesselMotion CaseDrive(const World& world) {
  const SceneDef& scene = world.scene();
  if (!scene.drive.enabled) return VesselMotion::AtRest();
  VesselMotion m;
  m.omega = scene.drive.omega;
  m.amplitude = world.plan().drive_amplitude;
  m.ramp_up = scene.drive.ramp_periods * DrivePeriod(scene);
  return m;
}

bool PrepareInitialState(World& world, std::uint64_t seed, const std::function<void(double)>& progress,
                         const std::function<bool()>& stop) {
  const SceneDef& scene = world.scene();
  const StepPlan& plan = world.plan();
  const long total = plan.PreparationSteps();
  // A settling step other than the run's (init.settle_dt_factor != 1) is set
  // before the first force evaluation and undone before the pre-shake; with
  // factor 1 the World keeps its step throughout and every bit as before.
  const bool own_settle_step = plan.settle_dt != plan.dt;

  world.SetBodyActive(kExtensionBody, true);
  world.SetVesselMotion(VesselMotion::AtRest());
  // The preparation ends at t = 0 (the factor-1 start is spelled as it always was, for the bits).
  world.SetTime(own_settle_step ? -static_cast<double>(plan.drag_steps + plan.free_steps) * plan.settle_dt -
                                      static_cast<double>(plan.preshake_steps) * plan.dt
                                : -static_cast<double>(total) * plan.dt);
  if (own_settle_step) world.SetTimeStep(plan.settle_dt);
  PlaceGrainsOnLattice(world, seed);
  world.Refresh();

  long done = 0;
  bool stopped = false;
  auto run = [&](long steps) {
    constexpr long kChunk = 2000;
    for (long s = 0; s < steps && !world.failure() && !stopped; s += kChunk) {
      if (stop && stop()) {
        stopped = true;
        return;
      }
      world.Steps(std::min(kChunk, steps - s));
      done += std::min(kChunk, steps - s);
      if (progress && total > 0) progress(static_cast<double>(done) / static_cast<double>(total));
    }
  };
  world.SetDrag(scene.init.drag);
  run(plan.drag_steps);
  world.SetDrag(0.0);
  run(plan.free_steps);
  if (own_settle_step) {
    world.SetTimeStep(plan.dt);
    world.Refresh();
  }
  if (plan.preshake_steps > 0) {
    world.SetVesselMotion(PreshakeDrive(scene, world.time()));
    run(plan.preshake_steps);
  }
  if (stopped) return false;
  world.SetBodyActive(kExtensionBody, false);
  world.SetVesselMotion(CaseDrive(world));
  world.SetTime(0.0);
  world.Refresh();
  return true;
}

}  // namespace vibrobed
