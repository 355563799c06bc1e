// Bed fields for the paper's open question (docs/MEASUREMENTS.md): packing
// fraction, granular temperature and coarse-grained stress over named regions
// and per cell, phase-resolved; the force of the grains on the tube's columns;
// the vertical grain flux through the tube's lower opening.
//
// Each is a scene measurement ("fields", "tube_force", "mouth_flux"); an
// unnamed one is neither allocated nor evaluated (BedMeasurer is built only
// when one is named, and each part only when its own name is listed).
#pragma once

#include <array>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace vibrobed {

class World;
struct SceneDef;
struct ParticleArrays;

inline constexpr int kMaxMeasurePhases = 16;

// Lab-frame regions (the tube is at rest in the lab): inside the tube
// between the columns' inner surfaces, outside beside the columns' outer
// surfaces, both from Hs up to Hs + measure.region_height; the mouth, one grain
// diameter just below Hs between the columns; the bulk below it, wall to wall,
// from the vessel floor's top.
enum BedRegion : int { kInside = 0, kOutside = 1, kMouth = 2, kBulk = 3, kRegionCount = 4 };
inline constexpr std::array<std::string_view, kRegionCount> kRegionNames = {"inside", "outside", "mouth", "bulk"};

// Per region and per cell: area fraction, granular temperature, stress
// (compressive positive) and the pressure (sxx + szz) / 2.
enum BedQuantity : int {
  kPackingFraction = 0,
  kTemperature = 1,
  kPressure = 2,
  kStressXX = 3,
  kStressXZ = 4,
  kStressZZ = 5,
  kQuantityCount = 6,
};
inline constexpr std::array<std::string_view, kQuantityCount> kQuantityNames = {
    "packing_fraction", "granular_temperature", "pressure", "stress_xx", "stress_xz", "stress_zz"};

// Tube forces: on both columns together, of the grains touching their inner
// faces (the tube's side) and their outer faces. z: vertical (friction and
// drag; positive up); n: horizontal, positive pressing into the column. A
// sub-particle whose centre is below the column's lowest point (the lowest
// disc's centre, or the flat column's lower end) pushes on the column's end,
// not on a face: its vertical force is the end load, kept apart so that the
// face forces are the friction and drag the conjecture is about.
enum TubeForce : int {
  kForceZInner = 0,
  kForceZOuter = 1,
  kForceNInner = 2,
  kForceNOuter = 3,
  kForceZEnd = 4,
  kTubeForceCount = 5
};
inline constexpr std::array<std::string_view, kTubeForceCount> kTubeForceNames = {
    "tube_force_z_inner", "tube_force_z_outer", "tube_force_n_inner", "tube_force_n_outer", "tube_force_z_end"};

// A quantity sampled per phase in every window period: the per-phase means
// with their sems over the periods, and the mean over phases with its
// correlation-aware sem (stationarity.hpp) over the series of per-period
// phase averages.
struct PhaseSeries {
  std::vector<double> phase_mean, phase_sem;  // [phases]
  double mean = std::numeric_limits<double>::quiet_NaN();
  double sem = std::numeric_limits<double>::quiet_NaN();
  double inefficiency = std::numeric_limits<double>::quiet_NaN();
};

struct BedMeasures {
  int phases = 0;  // 0: nothing measured
  bool fields = false, tube_force = false, mouth_flux = false;
  std::array<std::array<PhaseSeries, kQuantityCount>, kRegionCount> region;
  std::array<PhaseSeries, kTubeForceCount> tube;
  PhaseSeries mouth_flux_up;  // net upward grain-centre crossings of the opening per period, per phase bin
  // Cells of the lab-frame grid [j * nx + i], phase-averaged window means and sems per quantity.
  int nx = 0, nz = 0;
  double cell = 0.0;
  std::array<std::vector<double>, kQuantityCount> cell_mean, cell_sem;
};

// One named scalar of BedMeasures (for the archive, status, the JSON summary).
struct BedScalar {
  std::string name;  // e.g. packing_fraction_inside, tube_force_z_inner, mouth_flux_up
  std::string units;
  std::string description;
  std::string_view measurement;  // the scene measurement that fills it
  int region = -1, quantity = -1, force = -1;  // which PhaseSeries; all -1: mouth_flux_up
  const PhaseSeries& Of(const BedMeasures& m) const;
  bool Measured(const BedMeasures& m) const;  // its measurement ran
};
// Every named scalar, regions first, then the tube forces, then the flux.
const std::vector<BedScalar>& BedScalars();

// ---- Building blocks, exposed for the analytic tests. ----

struct Box {
  double x0 = 0, x1 = 0, z0 = 0, z1 = 0;
  double Area() const { return (x1 - x0) * (z1 - z0); }
  bool Contains(double x, double z) const { return x >= x0 && x < x1 && z >= z0 && z < z1; }
};

// Fraction of the segment a -> b inside the box (Liang-Barsky clipping): the
// Irving-Kirkwood share of a contact's branch in a volume.
double SegmentFractionInside(const Box& box, double ax, double az, double bx, double bz);

// Grains as rigid bodies: centre of mass, its velocity and the grain's mass.
struct GrainState {
  std::vector<double> x, z, vx, vz, mass;
};
void GatherGrains(const World& world, GrainState& out);

// Contacts at the current state, with the force the integrator applied
// (the scene's pair law on the dashpot velocities): branch from the grain's
// centre of mass a to the other grain's centre of mass, or to the wall disc's
// centre, b; force f on the grain at a. Grain-grain contacts once per
// sub-particle pair; the flat walls and the plate are not included.
struct ContactSet {
  std::vector<double> ax, az, bx, bz, fx, fz;
  void Clear();
};
void GatherContacts(const World& world, const GrainState& grains, ContactSet& out);

// Packing fraction, temperature and stress in one region at one instant.
// Sub-particle disc areas by their centres (the composite grain's true area);
// temperature and kinetic stress from the grains' centre-of-mass velocities
// about their mean in the region: T = sum |v - u|^2 / (2 n), NaN below 2 grains;
// stress = (1/A) [sum M (v - u)(v - u) + sum_c frac_c (a - b) f_c].
// A region is a union of disjoint boxes (outside: one box on each side).
using Region = std::vector<Box>;
std::array<double, kQuantityCount> MeasureRegion(const Region& region, const ParticleArrays& p,
                                                 const GrainState& grains, const ContactSet& contacts);

// The regions of a scene with a tube, at vessel displacement vessel_z.
std::array<Region, kRegionCount> RegionBoxes(const SceneDef& scene, double vessel_z);

}  // namespace vibrobed
