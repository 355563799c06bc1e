// Everything one case produces: status, timing, measurements and monitors.
// Plain data; the archive layer writes it, the CLI prints its summary.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vibrobed/core/measure/bed_measures.hpp"
#include "vibrobed/core/particles.hpp"
#include "vibrobed/core/profile.hpp"

namespace vibrobed {

// kReserved: a row of an adaptive campaign that no decision has requested (yet).
enum class CaseStatus : int { kPending = 0, kRunning = 1, kDone = 2, kFailed = 3, kReserved = 4 };

// The one spelling of the status codes: kCaseStatusNames[code]. The archive
// exports it (attribute 'enum' of cases/status, docs/ARCHIVE.md), and the
// where-filter, `vibrobed status` and the Python reader take the names from
// it, none from a table of its own.
inline constexpr std::array<std::string_view, 5> kCaseStatusNames = {"pending", "running", "done", "failed",
                                                                     "reserved"};
static_assert(kCaseStatusNames.size() == static_cast<std::size_t>(CaseStatus::kReserved) + 1);

// CaseResult::stationarity_flags: delta z in the low bits, the per-period I from here.
inline constexpr int kIFlagShift = 8;

struct Snapshot {
  double time = 0.0;
  double vessel_z = 0.0;
  std::vector<double> x, z, vx, vz;  // all mobile sub-particles, lab frame
};

// docs/MODEL.md §7.3 diagnostics.
struct CaseMonitors {
  std::array<double, kPairClassCount> max_overlap{};
  double max_spring_strain = 0.0;
  long containment_activations = 0;
  int max_grains_outside = 0;  // over strobes
  int max_tunnelling = 0;      // ring discs inside a foreign centre disc, max over strobes
  double mean_tunnelling = 0.0;
  int max_below_bottom = 0;   // sub-particles below the bottom line, max over strobes
  int max_folded_grains = 0;  // World::CountFoldedGrains, max over strobes (recorded, not a failure)
  double folded_fraction = std::numeric_limits<double>::quiet_NaN();  // mean over strobes of folded / grains
  // Containment activations after t = 0 per vibration period (settling and pre-shake excluded).
  double containment_per_period = std::numeric_limits<double>::quiet_NaN();
  double energy_residual = std::numeric_limits<double>::quiet_NaN();  // |budget drift| / energy scale
  long neighbour_builds = 0;
};

struct CaseResult {
  CaseStatus status = CaseStatus::kPending;
  std::string reason;  // why it failed, empty when done
  long fail_step = -1;
  long steps = 0;  // steps after t = 0
  long settle_steps = 0;
  double dt = 0.0;
  double wall_s = 0.0;                    // whole case
  double timed_wall_s = 0.0;              // measurement window only
  double sub_particle_steps_per_s = 0.0;  // over the measurement window
  std::uint64_t seed = 0;
  std::uint64_t state_hash = 0;
  double final_kinetic_energy = 0.0;

  // Stroboscopic series, one entry per period 1..periods (strobe at the period's end).
  std::vector<double> strobe_time, z_inside, z_outside, delta_z;
  double initial_delta_z = std::numeric_limits<double>::quiet_NaN();
  double initial_z_outside = std::numeric_limits<double>::quiet_NaN();
  double delta_z_mean = std::numeric_limits<double>::quiet_NaN();
  double delta_z_sem = std::numeric_limits<double>::quiet_NaN();  // correlation-aware (stationarity.hpp)
  int delta_z_samples = 0;
  double delta_z_inefficiency = std::numeric_limits<double>::quiet_NaN();  // g: strobes per independent sample
  double delta_z_drift_z = std::numeric_limits<double>::quiet_NaN();       // halves of the window compared
  double delta_z_halves_diff = std::numeric_limits<double>::quiet_NaN();   // second half's mean - the first's
  int delta_z_transient = 0;  // detected end of the transient, in periods from t = 0
  double z_outside_mean = std::numeric_limits<double>::quiet_NaN();

  // Flow (measurement window).
  int window_periods = 0;
  double I = std::numeric_limits<double>::quiet_NaN();
  double I_per_period = std::numeric_limits<double>::quiet_NaN();  // I / window periods
  std::vector<double> I_period;                                    // Sum |net flux| within each window period
  std::vector<double> gross_period;                                // all face crossings within each window period
  // Stationarity of the per-period I over the window (transient counted from the window's start).
  double I_period_sem = std::numeric_limits<double>::quiet_NaN();
  double I_period_inefficiency = std::numeric_limits<double>::quiet_NaN();
  double I_period_drift_z = std::numeric_limits<double>::quiet_NaN();
  double I_period_halves_diff = std::numeric_limits<double>::quiet_NaN();
  int I_period_transient = 0;
  // I without persistent flow, its spread, and the random-walk bound (noise_floor.hpp).
  double I_noise_floor = std::numeric_limits<double>::quiet_NaN();
  double I_noise_sd = std::numeric_limits<double>::quiet_NaN();
  double I_noise_walk = std::numeric_limits<double>::quiet_NaN();
  double I_noise_plateau = std::numeric_limits<double>::quiet_NaN();  // caged share of the floor's variance
  // StationarityFlag bits of delta z, and of the per-period I shifted by kIFlagShift.
  std::uint32_t stationarity_flags = 0;
  int flow_nx = 0, flow_nz = 0;
  double flow_cell = 0.0;
  std::vector<double> flow_jx, flow_jz, displacement_x, displacement_z;

  // Bed fields, tube force, mouth flux (only the named ones; phases = 0: none).
  BedMeasures bed;

  CaseMonitors monitors;
  std::vector<Snapshot> snapshots;
  StepProfile profile;
};

const char* StatusName(CaseStatus status);
// The status named `name` (a kCaseStatusNames entry), or nullopt.
std::optional<CaseStatus> StatusFromName(std::string_view name);
// "0 pending\n1 running\n...": the table as the archive stores it.
std::string StatusEnumText();

}  // namespace vibrobed
