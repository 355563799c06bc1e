// The serial DEM world: composite grains, prescribed walls, one pair law.
//
// World::Step is an ordered list of phases (Box2D b2World::Step, LAMMPS
// Verlet::run), each timed into a StepProfile. Only the effects the SceneDef
// names are built and evaluated.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vibrobed/core/contact_law.hpp"
#include "vibrobed/core/neighbour_list.hpp"
#include "vibrobed/core/particles.hpp"
#include "vibrobed/core/profile.hpp"
#include "vibrobed/core/scene_def.hpp"
#include "vibrobed/core/step_plan.hpp"
#include "vibrobed/core/vessel_motion.hpp"

namespace vibrobed {

enum Body : int { kVesselBody = 0, kExtensionBody = 1, kTubeBody = 2, kBodyCount = 3 };

// Energy budget (docs/MODEL.md §8): Total() + dissipated - wall_work is constant.
struct EnergyAccount {
  double kinetic = 0.0;
  double gravity = 0.0;     // m g z summed
  double elastic = 0.0;     // springs, contacts, plate, containment, flat walls
  double dissipated = 0.0;  // time integral of dashpot and drag power
  double wall_work = 0.0;   // time integral of the power the moving walls put in
  double Total() const { return kinetic + gravity + elastic; }
  double Budget() const { return Total() + dissipated - wall_work; }
};

// Running diagnostics gathered inside the force loops (docs/MODEL.md §7.3).
struct ForceMonitors {
  std::array<double, kPairClassCount> max_overlap{};
  double max_spring_strain = 0.0;    // max |d - l| / l of internal springs
  long containment_activations = 0;  // sub-particle-steps with a side backstop pushing
};

struct Failure {
  std::string reason;
  long step = 0;
};

class World {
 public:
  explicit World(const SceneDef& scene);

  void Step();
  void Steps(long n) {
    for (long s = 0; s < n && !failure_; ++s) Step();
  }

  // Recompute lists and forces after positions or velocities were set from outside.
  void Refresh();

  // Grain placement for initial states: the grain's reference shape at centre
  // (cx, cz), orientation theta, translating with (vx, vz).
  void PlaceGrain(int grain, double cx, double cz, double theta, double vx, double vz);

  void SetVesselMotion(const VesselMotion& motion);
  void SetTime(double t);
  void SetDrag(double drag) { drag_ = drag; }
  // A step other than the scene's (the preparation's settling stages); call
  // Refresh() after it, which restarts the Gear predictor at the new step.
  void SetTimeStep(double dt) { dt_ = dt; }
  void SetBodyActive(Body body, bool active);

  const SceneDef& scene() const { return scene_; }
  // The values derived from the scene (dt, steps per period, sub-particles per grain, amplitudes).
  const StepPlan& plan() const { return plan_; }
  double time() const { return time_; }
  double dt() const { return dt_; }
  long step_count() const { return step_; }
  int grain_count() const { return grain_count_; }
  int per_grain() const { return per_grain_; }
  const ParticleArrays& particles() const { return p_; }
  ParticleArrays& mutable_particles() { return p_; }
  const WallDiscs& walls() const { return walls_; }
  bool body_active(Body body) const { return body_active_[body]; }
  double BodyOffset(Body body) const { return body_z_[body]; }
  const Bonds& bonds() const { return bonds_; }
  const NeighbourList& neighbours() const { return neighbours_; }
  const VesselMotion& vessel_motion() const { return motion_; }
  double vessel_z() const { return body_z_[kVesselBody]; }
  double vessel_vz() const { return body_vz_[kVesselBody]; }

  const StepProfile& profile() const { return profile_; }
  StepProfile& mutable_profile() { return profile_; }
  const EnergyAccount& energy() const { return energy_; }
  const ForceMonitors& monitors() const { return monitors_; }
  // Vertical force all walls, tube and plate put on the grains in the last force evaluation.
  double wall_vertical_force() const { return wall_fz_; }
  const std::optional<Failure>& failure() const { return failure_; }

  double KineticEnergy() const;
  // Tests the state now: non-finite values, torn grains, escaped grains.
  std::optional<Failure> CheckHealth() const;
  // Ring discs whose centre lies inside a foreign centre disc.
  int CountTunnelling() const;
  // Sub-particles whose centre is below the vessel's bottom line.
  int CountBelowBottom() const;
  // Grains whose centre is outside the side walls or below the bottom line.
  int CountGrainsOutside() const;
  // Grains folded: a ring disc pushed past its own centre disc can rest on the
  // opposite ring with all eight springs at rest length (there are no contacts
  // inside a grain), which the strain criterion cannot see. Counted by a ring
  // diagonal (1-3 or 2-4; 2 (Rc + Rr) intact) shorter than Rc + Rr.
  int CountFoldedGrains() const;

 private:
  void BuildWalls();
  void BuildBonds();
  void UpdateBodies();
  // Which lists the displacement criterion asks to rebuild (RebuildFlags).
  int NeedRebuild();
  // Rebuilds the mobile list and the vessel's wall list; with `lab_too` also
  // the lab-fixed walls' list.
  void RebuildNeighbours(bool lab_too = true);
  void RebuildLabWalls();
  void ComputeForces(PhaseTimer& timer);
  template <bool kEnergy, bool kMonitor>
  void ComputeForcesImpl(PhaseTimer& timer);
  void VerletFirstHalf();
  void VerletSecondHalf();

  SceneDef scene_;
  StepPlan plan_;
  int grain_count_ = 0;
  int per_grain_ = 1;
  double dt_ = 0.0;
  double time_ = 0.0;
  long step_ = 0;
  double inv_mass_ = 1.0;
  double drag_ = 0.0;

  ParticleArrays p_;
  GearArrays gear_;
  Bonds bonds_;
  WallDiscs walls_;
  std::array<bool, kBodyCount> body_active_{};
  std::array<bool, kBodyCount> body_moves_{};  // moves with the vessel
  std::array<double, kBodyCount> body_z_{};
  std::array<double, kBodyCount> body_vz_{};
  VesselMotion motion_;

  SpringDashpot bond_law_;
  SpringDashpot contact_law_;

  NeighbourList neighbours_;
  // Positions at the last full build (mobile pairs and the vessel's walls)
  // and at the last build of the lab-fixed walls' list (lab frame criterion).
  std::vector<double> x_at_build_, z_at_build_;
  std::vector<double> x_at_lab_build_, z_at_lab_build_;
  double vessel_z_at_build_ = 0.0;
  // Common displacement subtracted in the mobile-pair criterion (the mean
  // displacement seen by the previous check; any common vector is valid).
  double shift_x_ = 0.0, shift_z_ = 0.0;
  bool rebuild_needed_ = true;
  // The displacement check done by the Verlet kick-drift for this step.
  DisplacementMaxima displacements_;
  bool displacements_fresh_ = false;
  // Radius of each sub-particle kind (centre or disc, ring), rest length of
  // each mobile pair class and of each wall pair class.
  std::array<double, 2> kind_radius_{};
  std::array<double, 3> pair_rest_{};
  std::array<double, 2> wall_rest_{};
  std::array<double, 2> tube_rest_{};  // the tube's disc columns (the lab-fixed wall list)
  bool tube_flat_ = false;             // the smooth tube: flat columns, no tube discs
  bool vessel_wall_discs_ = false;  // the scene has disc walls moving with the vessel
  // Scratch of the force loops and the list builds, reused every step.
  std::vector<std::int32_t> contact_;
  std::vector<double> offsets_;
  std::vector<bool> select_moving_, select_fixed_, select_active_;

  StepProfile profile_;
  EnergyAccount energy_;
  ForceMonitors monitors_;
  double power_in_ = 0.0;    // wall power of the last force evaluation
  double power_lost_ = 0.0;  // dissipated power of the last force evaluation
  bool have_power_ = false;
  double wall_fz_ = 0.0;
  std::optional<Failure> failure_;
};

}  // namespace vibrobed
