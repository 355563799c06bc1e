#include "cross_checks.hpp"

#include <fmt/format.h>

#include "vibrobed/core/scene_checks.hpp"

namespace vibrobed::scene::detail {
namespace {

double GrainRadius(const SceneDef& def) {
  return def.grains.shape == GrainShape::kDisc ? def.grains.disc_radius : def.grains.centre_radius;
}

std::optional<KeyProblem> CheckLists(const SceneDef& def, const ListedNames& listed) {
  if (listed.tube_effect && !def.tube.enabled) {
    return KeyProblem{"scene.effects", "effect \"tube\" is listed but the scene has no [tube] section"};
  }
  if (listed.snapshots_measurement && def.measure.snapshot_every == 0 && def.measure.snapshot_phases.empty()) {
    return KeyProblem{"scene.measurements",
                      "measurement \"snapshots\" needs [measure] snapshot_every > 0 or snapshot_phases"};
  }
  if (def.tube.enabled && def.neighbour.method == NeighbourMethod::kBruteForce &&
      TubeDiscRadius(def) != def.vessel.wall_radius) {
    return KeyProblem{"tube.wall_radius", "a tube radius other than vessel.wall_radius needs neighbour.method = "
                                          "\"verlet_list\" (the brute-force oracle has one wall radius)"};
  }
  if ((def.measure.fields || def.measure.tube_force || def.measure.mouth_flux) && !def.tube.enabled) {
    return KeyProblem{"scene.measurements",
                      "measurements \"fields\", \"tube_force\" and \"mouth_flux\" need a [tube] section"};
  }
  return std::nullopt;
}

std::optional<KeyProblem> CheckRun(const SceneDef& def) {
  if (def.run.transient_periods >= def.run.periods) {
    return KeyProblem{"run.transient_periods", fmt::format("transient_periods ({}) must be less than run.periods ({})",
                                                           def.run.transient_periods, def.run.periods)};
  }
  const double dt = ActualDt(def);
  const double limit = StableDtLimit(def);
  const double allowed = def.run.max_dt_fraction * limit;
  const double bound = StabilityBound(def.run.integrator);
  const char* integrator = def.run.integrator == Integrator::kGear ? "Gear" : "Verlet";
  if (dt > allowed) {
    const std::string what = fmt::format("time step too large: actual dt {:.6g} (from target {:.6g})", dt, def.run.dt);
    if (def.run.max_dt_fraction == 1.0) {
      return KeyProblem{"run.dt", fmt::format("{} exceeds the {} stability limit {:g}/omega_max = {:.6g}", what,
                                              integrator, bound, limit)};
    }
    return KeyProblem{"run.dt", fmt::format("{} exceeds run.max_dt_fraction {:.6g} x the {} stability limit "
                                            "{:g}/omega_max {:.6g} = {:.6g}",
                                            what, def.run.max_dt_fraction, integrator, bound, limit, allowed)};
  }
  // The settling stages step dt x init.settle_dt_factor: the same limit holds there.
  const double settle_dt = dt * def.init.settle_dt_factor;
  if (settle_dt > allowed) {
    return KeyProblem{"init.settle_dt_factor",
                      fmt::format("settling step too large: init.settle_dt_factor {:.6g} x actual dt {:.6g} = {:.6g} "
                                  "exceeds run.max_dt_fraction {:.6g} x the {} stability limit {:g}/omega_max {:.6g} = "
                                  "{:.6g}",
                                  def.init.settle_dt_factor, dt, settle_dt, def.run.max_dt_fraction, integrator, bound,
                                  limit, allowed)};
  }
  return std::nullopt;
}

std::optional<KeyProblem> CheckTube(const SceneDef& def) {
  if (!def.tube.enabled) return std::nullopt;
  const double outer = def.tube.dc + 2.0 * TubeDiscRadius(def);
  if (outer >= def.vessel.width) {
    return KeyProblem{"tube.dc", fmt::format("Dc wider than the vessel: tube.dc + 2 vessel.wall_radius = {:.6g} "
                                             ">= vessel.width = {:.6g}",
                                             outer, def.vessel.width)};
  }
  const double top = def.tube.hs + def.tube.hc;
  const double bed = ExpectedTopGrainHeight(def) + 2.0 * GrainRadius(def);
  if (top <= bed) {
    return KeyProblem{"tube.hc", fmt::format("tube top below the bed: tube.hs + tube.hc = {:.6g} <= expected top "
                                             "grain height + 2 grain radii = {:.6g}",
                                             top, bed)};
  }
  return std::nullopt;
}

}  // namespace

std::optional<KeyProblem> FindCrossFieldProblem(const SceneDef& def, const ListedNames& listed) {
  if (auto problem = CheckLists(def, listed)) return problem;
  if (auto problem = CheckTube(def)) return problem;
  if (auto problem = FindBoundsProblem(def)) return problem;
  return CheckRun(def);
}

}  // namespace vibrobed::scene::detail
