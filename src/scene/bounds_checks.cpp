// Bounds of physical sense and size on one case (input_limits.hpp): a case that
// would take 0 steps or 1e300, or allocate 1e300 wall discs, is refused while
// parsing, naming the key that is most to blame.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>

#include "cross_checks.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/scene/input_limits.hpp"

namespace vibrobed::scene::detail {
namespace {

const SceneDef kDefaults{};

// One key that feeds a count, and how to put it back to its default.
struct Candidate {
  const char* key;
  void (*reset)(SceneDef&);
};

#define VIBROBED_CANDIDATE(key, member)                   \
  Candidate {                                             \
    key, [](SceneDef& s) { s.member = kDefaults.member; } \
  }

// The key to blame: the one whose default value brings `badness` down the most
// (1e9 periods, not the periods' own default dt; a spacing of 0.001, not the width).
template <typename Badness>
const char* Culprit(const SceneDef& def, Badness badness, std::initializer_list<Candidate> candidates) {
  const char* best = candidates.begin()->key;
  double best_value = std::numeric_limits<double>::infinity();
  for (const Candidate& c : candidates) {
    SceneDef reset = def;
    c.reset(reset);
    const double value = badness(reset);
    if (value < best_value) {
      best_value = value;
      best = c.key;
    }
  }
  return best;
}

// Everything in double: the counts may be far beyond any integer type.
double StepsPerPeriod(const SceneDef& def) { return std::round(DrivePeriod(def) / def.run.dt); }

double StepsPerCase(const SceneDef& def) {
  const double per_period = std::max(1.0, StepsPerPeriod(def));
  const double dt = DrivePeriod(def) / per_period;
  const double run = std::max(1.0, std::round(def.run.periods)) * per_period;
  const double settle = (def.init.drag_time + def.init.free_settle_time) / (dt * def.init.settle_dt_factor);
  const double preshake = def.init.preshake_periods * (2.0 * std::numbers::pi / def.init.preshake_omega) / dt;
  return run + settle + preshake;
}

std::optional<KeyProblem> CheckSteps(const SceneDef& def) {
  const double per_period = StepsPerPeriod(def);
  if (per_period < kMinStepsPerPeriod) {
    const char* key = Culprit(def, [](const SceneDef& s) { return -StepsPerPeriod(s); },
                              {VIBROBED_CANDIDATE("run.dt", run.dt), VIBROBED_CANDIDATE("drive.omega", drive.omega)});
    return KeyProblem{key, fmt::format("the drive period 2 pi / drive.omega = {:.6g} spans {:g} time steps of run.dt "
                                       "= {:.6g}, fewer than the {:g} needed to resolve it",
                                       DrivePeriod(def), per_period, def.run.dt, kMinStepsPerPeriod)};
  }
  const double total = StepsPerCase(def);
  if (total > kMaxStepsPerCase) {
    const char* key =
        Culprit(def, StepsPerCase,
                {VIBROBED_CANDIDATE("run.periods", run.periods), VIBROBED_CANDIDATE("run.dt", run.dt),
                 VIBROBED_CANDIDATE("drive.omega", drive.omega), VIBROBED_CANDIDATE("init.drag_time", init.drag_time),
                 VIBROBED_CANDIDATE("init.free_settle_time", init.free_settle_time),
                 VIBROBED_CANDIDATE("init.settle_dt_factor", init.settle_dt_factor),
                 VIBROBED_CANDIDATE("init.preshake_periods", init.preshake_periods),
                 VIBROBED_CANDIDATE("init.preshake_omega", init.preshake_omega)});
    return KeyProblem{key, fmt::format("the case would take {:.3g} time steps of {:.6g} (run.periods, init.drag_time, "
                                       "init.free_settle_time and the pre-shake together), more than the limit of "
                                       "{:g} steps per case",
                                       total, DrivePeriod(def) / per_period, kMaxStepsPerCase)};
  }
  return std::nullopt;
}

// As World::BuildWalls places them: floor, two sides, the fill extension, the tube.
double WallSubParticles(const SceneDef& def) {
  if (def.vessel.walls != WallKind::kDiscs) return 0.0;
  const double spacing = def.vessel.spacing;
  const double sides = std::round(def.vessel.height / spacing);
  const double extension = std::max(0.0, std::floor(def.init.fill_height / spacing) - sides);
  const double tube = def.tube.enabled ? std::round(def.tube.hc / spacing) + 1.0 : 0.0;
  return std::round(def.vessel.width / spacing) + 1.0 + 2.0 * (sides + extension + tube);
}

std::optional<KeyProblem> CheckWalls(const SceneDef& def) {
  const double total = WallSubParticles(def);
  if (total <= kMaxWallSubParticles) return std::nullopt;
  const char* key =
      Culprit(def, WallSubParticles,
              {VIBROBED_CANDIDATE("vessel.spacing", vessel.spacing), VIBROBED_CANDIDATE("vessel.width", vessel.width),
               VIBROBED_CANDIDATE("vessel.height", vessel.height),
               VIBROBED_CANDIDATE("init.fill_height", init.fill_height), VIBROBED_CANDIDATE("tube.hc", tube.hc)});
  return KeyProblem{key, fmt::format("the walls would have {:.3g} sub-particles (vessel.width, vessel.height, "
                                     "init.fill_height and tube.hc over vessel.spacing = {:.6g}), more than the "
                                     "limit of {:g}",
                                     total, def.vessel.spacing, kMaxWallSubParticles)};
}

// The flow grid has cells of one grain diameter over the vessel (FlowTracker).
double FlowCell(const SceneDef& def) {
  return def.grains.shape == GrainShape::kDisc ? 2 * def.grains.disc_radius : 2 * def.grains.centre_radius;
}

double FlowCells(const SceneDef& def) {
  const double cell = FlowCell(def);
  return std::max(1.0, std::ceil(def.vessel.width / cell)) * std::max(1.0, std::ceil(def.vessel.height / cell));
}

std::optional<KeyProblem> CheckFlowCells(const SceneDef& def) {
  const double cells = FlowCells(def);
  if (cells <= kMaxFlowCells) return std::nullopt;
  const char* key = Culprit(
      def, FlowCells,
      {VIBROBED_CANDIDATE("vessel.width", vessel.width), VIBROBED_CANDIDATE("vessel.height", vessel.height),
       def.grains.shape == GrainShape::kDisc ? VIBROBED_CANDIDATE("grains.disc_radius", grains.disc_radius)
                                             : VIBROBED_CANDIDATE("grains.centre_radius", grains.centre_radius)});
  return KeyProblem{key, fmt::format("the flow grid over the vessel (cells of one grain diameter, {:.6g}) would have "
                                     "{:.3g} cells, more than the limit of {:g}",
                                     FlowCell(def), cells, kMaxFlowCells)};
}

double SnapshotValues(const SceneDef& def) {
  if (def.measure.snapshot_every <= 0) return 0.0;
  const double periods = std::max(1.0, std::round(def.run.periods));
  const double frames = (std::floor(periods / def.measure.snapshot_every) + 1.0) *
                        static_cast<double>(std::max<std::size_t>(1, def.measure.snapshot_phases.size()));
  return frames * def.grains.count * (def.grains.shape == GrainShape::kPoeschel ? 5.0 : 1.0);
}

std::optional<KeyProblem> CheckSnapshots(const SceneDef& def) {
  const double values = SnapshotValues(def);
  if (values <= kMaxSnapshotValues) return std::nullopt;
  const char* key =
      Culprit(def, SnapshotValues,
              {VIBROBED_CANDIDATE("measure.snapshot_every", measure.snapshot_every),
               VIBROBED_CANDIDATE("measure.snapshot_phases", measure.snapshot_phases),
               VIBROBED_CANDIDATE("run.periods", run.periods), VIBROBED_CANDIDATE("grains.count", grains.count)});
  return KeyProblem{key, fmt::format("the snapshots would hold {:.3g} sub-particle positions (frames x "
                                     "sub-particles), more than the limit of {:g} per case",
                                     values, kMaxSnapshotValues)};
}

#undef VIBROBED_CANDIDATE

std::optional<KeyProblem> CheckFill(const SceneDef& def) {
  if (def.init.lattice_rows > 0 || def.init.fill_height >= def.init.lattice_z0) return std::nullopt;
  return KeyProblem{"init.fill_height", fmt::format("init.fill_height = {:.6g} is below init.lattice_z0 = {:.6g}, "
                                                    "where the first grains are placed",
                                                    def.init.fill_height, def.init.lattice_z0)};
}

}  // namespace

std::optional<KeyProblem> FindBoundsProblem(const SceneDef& def) {
  if (auto problem = CheckSteps(def)) return problem;
  if (auto problem = CheckWalls(def)) return problem;
  if (auto problem = CheckFlowCells(def)) return problem;
  if (auto problem = CheckSnapshots(def)) return problem;
  return CheckFill(def);
}

}  // namespace vibrobed::scene::detail
