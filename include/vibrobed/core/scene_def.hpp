// Definition structs for one simulation (Box2D b2WorldDef style).
//
// A parsed scene file becomes a SceneDef; the core never parses text. Every
// default is the value of docs/MODEL.md (paper units: lengths as in the
// paper, sub-particle mass 1, g = 9.8). An effect that is not enabled is
// neither built nor evaluated by the World.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vibrobed {

enum class GrainShape {
  kPoeschel,  // 5 sub-particles: centre disc + 4 ring discs, 8 internal springs
  kDisc,      // one disc per grain, no internal springs
};

enum class Integrator {
  kVerlet,  // velocity Verlet (kick-drift-kick), dashpots use predicted velocity
  kGear,    // 5-value Gear predictor-corrector
};

enum class WallKind {
  kDiscs,  // vessel built of Rv sub-particles (the paper's model)
  kFlat,   // flat floor and side walls (LAMMPS wall/gran comparison)
  kNone,   // no vessel walls at all (free grains, for analytic tests)
};

enum class NeighbourMethod {
  kVerletList,  // cell-binned Verlet list with a skin, displacement criterion
  kBruteForce,  // O(N^2) all pairs: test oracle only
};

struct GrainsDef {
  int count = 200;  // number of grains, >= 1
  GrainShape shape = GrainShape::kPoeschel;
  double centre_radius = 3.0;  // Rc
  double ring_radius = 0.5;    // Rr
  double disc_radius = 3.0;    // radius when shape = disc
  double sub_mass = 1.0;       // mass of every sub-particle
};

// The one pair law: F_i = [k (d - l) + gamma (v_ij . n)] n.
struct ContactDef {
  double k = 600.0;           // spring constant
  double gamma = 2.0;         // dashpot constant
  bool clip_tensile = false;  // clip the dashpot when the total contact force turns attractive
  // s: every stiffness (pairs, internal springs, plate, containment) times s, every dashpot
  // times sqrt(s), the target step divided by sqrt(s) (StepPlan resolves it; docs/MODEL.md §2.1).
  double stiffness_scale = 1.0;
};

struct VesselDef {
  WallKind walls = WallKind::kDiscs;
  double width = 90.0;       // Dv, between side-wall centre lines
  double height = 135.0;     // Hv, top wall sub-particle centre
  double wall_radius = 1.5;  // Rv
  double spacing = 3.0;      // distance between neighbouring wall sub-particles
};

// Vessel motion z_v(t) = A(t) sin(omega t), A ramps 0 -> Gamma g / omega^2.
struct DriveDef {
  bool enabled = true;        // effect "vibration"; off: vessel at rest
  double gamma = 5.0;         // Gamma = a omega^2 / g, dimensionless
  double omega = 3.0;         // angular frequency; also sets the period T even when at rest
  double ramp_periods = 3.0;  // linear amplitude ramp, in periods
};

// Two columns of Rv sub-particles at x = Dv/2 +- Dc/2, static in the lab frame.
struct TubeDef {
  bool enabled = false;  // true iff the scene has a [tube] section
  double dc = 30.0;      // centre-line distance of the columns
  double hs = 45.0;      // height of the lowest tube sub-particle
  double hc = 105.0;     // column length (docs/MODEL.md: 105, not the paper's 10.5)
  // false: the columns are not simulated, but dc, hs and hc still say where
  // delta z is measured. The no-tube control of a tube case.
  bool columns = true;
  // The tube's own walls, independent of the vessel's (docs/MODEL.md §3):
  // "discs", columns of sub-particles (rough: their spacing sets the
  // roughness), or "flat", smooth flat columns of half-thickness wall_radius.
  WallKind walls = WallKind::kDiscs;
  double wall_radius = 0.0;  // 0: vessel.wall_radius
  double spacing = 0.0;      // 0: vessel.spacing (discs only)
};

// One-sided, undamped plate F_z = k' max(0, z_bottom - z) on sub-particle centres.
struct PlateDef {
  bool enabled = true;  // effect "bottom_plate"
  double k = 1200.0;    // k' = 2k
};

// Side backstops F_x = k' max(0, -x) + k' min(0, Dv - x) [deviation, docs/MODEL.md].
struct ContainmentDef {
  bool enabled = true;  // effect "side_containment"
  double k = 1200.0;
};

struct GravityDef {
  bool enabled = true;  // effect "gravity"
  double g = 9.8;
};

struct RunDef {
  double periods = 40.0;      // vibration periods after the initial state
  int transient_periods = 5;  // periods before the measurement window
  double dt = 1.0e-3;         // target; actual dt = T / round(T / dt)
  Integrator integrator = Integrator::kVerlet;
  std::uint64_t seed = 1;          // initial-state seed
  double max_dt_fraction = 1.0;    // refuse dt above this fraction of the stability limit
  double wall_time_limit_s = 0.0;  // 0: none
  double torn_strain = 0.5;        // a grain with an internal spring strained beyond this is torn: the case fails
};

// Initial-state protocol (docs/MODEL.md section 6).
struct InitDef {
  double lattice_spacing = 8.6;
  double lattice_z0 = 6.0;
  int lattice_rows = 0;            // > 0: a plain lattice of this many rows, no clearance rule (disc scenes)
  double clearance = 6.1;          // minimum distance of a site from any wall sub-particle
  double max_speed = 0.15;         // initial random speeds are below this
  double fill_height = 400.0;      // side walls extended up to here while filling
  double drag = 2.0;               // global drag coefficient during the first settle stage
  double drag_time = 40.0;         // time units with drag
  double free_settle_time = 20.0;  // time units with the model's own damping only
  // The drag and free-settle stages (vessel at rest) step settle_dt_factor x the
  // run's dt; 1 keeps every bit. 5 prepares the same state in a fifth of the
  // steps (docs/STATISTICS.md §4.2); the pre-shake always steps the run's dt.
  double settle_dt_factor = 1.0;
  int preshake_periods = 0;        // optional pre-shake before t = 0
  double preshake_gamma = 6.0;
  double preshake_omega = 3.0;
};

struct NeighbourDef {
  NeighbourMethod method = NeighbourMethod::kVerletList;
  double skin = 1.0;  // Verlet list skin; rebuild when any particle moved > skin / 2
};

// Measurements are only run when named (docs/MODEL.md section 7).
struct MeasureDef {
  bool delta_z = false;                 // z_i, z_o, delta_z at every strobe
  bool flow = false;                    // cell crossings, I, flow field, displacement field
  bool monitors = false;                // docs/MODEL.md §7.3 diagnostics (max overlaps, tunnelling, ...)
  bool energy = false;                  // energy budget (KE, potentials, dissipation, wall work)
  int snapshot_every = 0;               // snapshot of all sub-particles every K periods, 0: never
  std::vector<double> snapshot_phases;  // phases in [0, 1) of every period to snapshot at
  double strobe_phase = 0.0;            // phase of the stroboscopic sample
  // Bed fields (core/measure/bed_measures.hpp, docs/MEASUREMENTS.md); each needs a tube.
  bool fields = false;           // regions and per-cell packing, temperature, stress
  bool tube_force = false;       // force of the grains on the columns' inner and outer faces
  bool mouth_flux = false;       // vertical grain flux through the tube's lower opening
  int phases = 4;                // phase samples (fields) and phase bins (forces, flux) per period
  double field_cell = 6.0;       // cell size of the per-cell fields, lab frame
  double region_height = 24.0;   // inside and outside regions span [Hs, Hs + region_height]
};

// Radius and spacing of the tube's wall sub-particles (tube.wall_radius,
// tube.spacing; 0 there: the vessel's), in step_plan.cpp.
struct SceneDef;
double TubeDiscRadius(const SceneDef& scene);
double TubeSpacing(const SceneDef& scene);
// The tube has flat (smooth) columns in the simulation.
bool HasFlatTube(const SceneDef& scene);

struct SceneDef {
  std::string name = "unnamed";
  GrainsDef grains;
  ContactDef contact;
  VesselDef vessel;
  DriveDef drive;
  TubeDef tube;
  PlateDef plate;
  ContainmentDef containment;
  GravityDef gravity;
  bool internal_damping = true;  // effect "internal_damping": dashpot on internal springs
  RunDef run;
  InitDef init;
  NeighbourDef neighbour;
  MeasureDef measure;
};

}  // namespace vibrobed
