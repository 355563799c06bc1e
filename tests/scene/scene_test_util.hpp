// Shared helpers of the scene parser tests.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::scene::testing {

inline std::filesystem::path SourceDir() { return VIBROBED_SOURCE_DIR; }
inline std::filesystem::path ShippedScene(std::string_view name) { return SourceDir() / "campaigns" / "scenes" / name; }

// Write `text` to a fresh file in the test temp dir and return its path.
inline std::filesystem::path WriteTempFile(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "vibrobed_scene_tests";
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / name;
  std::ofstream(file) << text;
  return file;
}

inline SceneDef BuildText(const std::string& text, std::string_view name = "test.toml") {
  return SceneDocument::FromText(text, name).Build();
}

// The InputError thrown by `f`; fails the test if none is thrown.
template <class F>
InputError CatchInputError(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError thrown";
  return InputError("", 0, "", "none");
}

inline bool Contains(std::string_view text, std::string_view part) { return text.find(part) != std::string_view::npos; }

}  // namespace vibrobed::scene::testing

namespace vibrobed::scene::testing {

// Field-by-field equality of two definitions (SceneDef has no operator==).
inline void ExpectSameDef(const SceneDef& a, const SceneDef& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.grains.count, b.grains.count);
  EXPECT_EQ(a.grains.shape, b.grains.shape);
  EXPECT_EQ(a.grains.centre_radius, b.grains.centre_radius);
  EXPECT_EQ(a.grains.ring_radius, b.grains.ring_radius);
  EXPECT_EQ(a.grains.disc_radius, b.grains.disc_radius);
  EXPECT_EQ(a.grains.sub_mass, b.grains.sub_mass);
  EXPECT_EQ(a.contact.k, b.contact.k);
  EXPECT_EQ(a.contact.gamma, b.contact.gamma);
  EXPECT_EQ(a.contact.stiffness_scale, b.contact.stiffness_scale);
  EXPECT_EQ(a.contact.clip_tensile, b.contact.clip_tensile);
  EXPECT_EQ(a.vessel.walls, b.vessel.walls);
  EXPECT_EQ(a.vessel.width, b.vessel.width);
  EXPECT_EQ(a.vessel.height, b.vessel.height);
  EXPECT_EQ(a.vessel.wall_radius, b.vessel.wall_radius);
  EXPECT_EQ(a.vessel.spacing, b.vessel.spacing);
  EXPECT_EQ(a.drive.enabled, b.drive.enabled);
  EXPECT_EQ(a.drive.gamma, b.drive.gamma);
  EXPECT_EQ(a.drive.omega, b.drive.omega);
  EXPECT_EQ(a.drive.ramp_periods, b.drive.ramp_periods);
  EXPECT_EQ(a.tube.enabled, b.tube.enabled);
  EXPECT_EQ(a.tube.dc, b.tube.dc);
  EXPECT_EQ(a.tube.hs, b.tube.hs);
  EXPECT_EQ(a.tube.hc, b.tube.hc);
  EXPECT_EQ(a.tube.columns, b.tube.columns);
  EXPECT_EQ(a.plate.enabled, b.plate.enabled);
  EXPECT_EQ(a.plate.k, b.plate.k);
  EXPECT_EQ(a.containment.enabled, b.containment.enabled);
  EXPECT_EQ(a.containment.k, b.containment.k);
  EXPECT_EQ(a.gravity.enabled, b.gravity.enabled);
  EXPECT_EQ(a.gravity.g, b.gravity.g);
  EXPECT_EQ(a.internal_damping, b.internal_damping);
  EXPECT_EQ(a.run.periods, b.run.periods);
  EXPECT_EQ(a.run.transient_periods, b.run.transient_periods);
  EXPECT_EQ(a.run.dt, b.run.dt);
  EXPECT_EQ(a.run.integrator, b.run.integrator);
  EXPECT_EQ(a.run.seed, b.run.seed);
  EXPECT_EQ(a.run.max_dt_fraction, b.run.max_dt_fraction);
  EXPECT_EQ(a.run.wall_time_limit_s, b.run.wall_time_limit_s);
  EXPECT_EQ(a.run.torn_strain, b.run.torn_strain);
  EXPECT_EQ(a.init.lattice_spacing, b.init.lattice_spacing);
  EXPECT_EQ(a.init.lattice_z0, b.init.lattice_z0);
  EXPECT_EQ(a.init.lattice_rows, b.init.lattice_rows);
  EXPECT_EQ(a.init.clearance, b.init.clearance);
  EXPECT_EQ(a.init.max_speed, b.init.max_speed);
  EXPECT_EQ(a.init.fill_height, b.init.fill_height);
  EXPECT_EQ(a.init.drag, b.init.drag);
  EXPECT_EQ(a.init.drag_time, b.init.drag_time);
  EXPECT_EQ(a.init.free_settle_time, b.init.free_settle_time);
  EXPECT_EQ(a.init.settle_dt_factor, b.init.settle_dt_factor);
  EXPECT_EQ(a.init.preshake_periods, b.init.preshake_periods);
  EXPECT_EQ(a.init.preshake_gamma, b.init.preshake_gamma);
  EXPECT_EQ(a.init.preshake_omega, b.init.preshake_omega);
  EXPECT_EQ(a.neighbour.method, b.neighbour.method);
  EXPECT_EQ(a.neighbour.skin, b.neighbour.skin);
  EXPECT_EQ(a.measure.delta_z, b.measure.delta_z);
  EXPECT_EQ(a.measure.flow, b.measure.flow);
  EXPECT_EQ(a.measure.monitors, b.measure.monitors);
  EXPECT_EQ(a.measure.energy, b.measure.energy);
  EXPECT_EQ(a.measure.snapshot_every, b.measure.snapshot_every);
  EXPECT_EQ(a.measure.snapshot_phases, b.measure.snapshot_phases);
  EXPECT_EQ(a.measure.strobe_phase, b.measure.strobe_phase);
}

}  // namespace vibrobed::scene::testing
