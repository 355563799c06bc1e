// Scene builders shared by the tests and benchmarks (Box2D shared/ style; the
// vibrobed::testing library, not the production core).
// Each returns the same SceneDef as the scene file of the same name under
// campaigns/scenes/ (a scene test checks that they agree).
#pragma once

#include "vibrobed/core/scene_def.hpp"

namespace vibrobed::scenes {

// campaigns/scenes/maeno1995.toml: the paper's case with every effect.
inline SceneDef Maeno1995(double gamma = 5.0, double omega = 3.0, double dc = 30.0) {
  SceneDef s;
  s.name = "maeno1995";
  s.drive.gamma = gamma;
  s.drive.omega = omega;
  s.tube.enabled = true;
  s.tube.dc = dc;
  s.measure.delta_z = true;
  s.measure.flow = true;
  s.measure.monitors = true;
  s.run.torn_strain = 0.9;  // documented deviation in maeno1995.toml
  return s;
}

// campaigns/scenes/maeno1995_notube.toml: the control without the tube.
inline SceneDef Maeno1995NoTube(double gamma = 5.0, double omega = 3.0) {
  SceneDef s = Maeno1995(gamma, omega);
  s.name = "maeno1995_notube";
  s.tube.enabled = false;
  return s;
}

// campaigns/scenes/discs.toml: N equal discs in a flat-walled vibrated box,
// the scene compared with LAMMPS. The box widens with N (180 for 1000).
inline SceneDef Discs(int count = 1000) {
  SceneDef s;
  s.name = "discs";
  s.grains.count = count;
  s.grains.shape = GrainShape::kDisc;
  s.grains.disc_radius = 3.0;
  s.vessel.walls = WallKind::kFlat;
  s.vessel.width = 180.0 * count / 1000.0;
  s.vessel.height = 400.0;
  s.drive.ramp_periods = 0.0;
  s.plate.enabled = false;
  s.containment.enabled = false;
  s.internal_damping = false;
  s.run.dt = 0.002;
  s.run.periods = 30;
  s.run.transient_periods = 10;
  s.init.lattice_rows = 40;
  s.init.drag_time = 0.0;
  s.init.free_settle_time = 0.0;
  return s;
}

// Free grains in empty space: no walls, no fields. Tests add what they need.
inline SceneDef Bare(int grains, GrainShape shape) {
  SceneDef s;
  s.name = "bare";
  s.grains.count = grains;
  s.grains.shape = shape;
  s.vessel.walls = WallKind::kNone;
  s.drive.enabled = false;
  s.plate.enabled = false;
  s.containment.enabled = false;
  s.gravity.enabled = false;
  return s;
}

}  // namespace vibrobed::scenes
