// Runs the bed measurements of bed_measures.hpp over a case's measurement
// window. The case runner builds one only when the scene names "fields",
// "tube_force" or "mouth_flux"; each part allocates and evaluates only for its
// own name.
//
// Fields are instantaneous samples at the phases k / P of every period
// (P = measure.phases; k = 0 at the period's end, like the strobe). The tube
// force and the mouth flux are integrated over every step, binned by phase:
// bin k holds the steps of [k / P, (k + 1) / P) of the period.
#pragma once

#include <cstdint>
#include <vector>

#include "vibrobed/core/measure/bed_measures.hpp"

namespace vibrobed {

class BedMeasurer {
 public:
  BedMeasurer(const SceneDef& scene, long steps_per_period);

  // The window's first step is about to run.
  void Begin(const World& world);
  // After step `step_in_period` (0-based) of a window period.
  void AfterStep(const World& world, long step_in_period);
  // Closes a window period.
  void EndPeriod();
  BedMeasures Finish() const;

  // Instances built and evaluations (field samples plus per-step force and
  // flux passes) in this process: what "costs nothing when unnamed" is tested by.
  static std::int64_t instances();
  static std::int64_t evaluations();

  // The same per-step parts on explicit state (tests).
  void SampleFields(const World& world, int phase);
  void AddTubeForce(const World& world, int bin);
  void TrackFlux(const std::vector<double>& x, const std::vector<double>& z, int bin);

 private:
  int PhaseOfStep(long step_in_period) const;  // sample phase after this step, -1: none
  int BinOfStep(long step_in_period) const;

  const SceneDef& scene_;
  long spp_;
  int phases_;
  bool fields_, tube_force_, mouth_flux_;
  // Geometry of the tube's opening.
  double x_left_ = 0.0, x_right_ = 0.0, mouth_z_ = 0.0;

  // Fields: this period's samples [(region * Q + q) * P + k] and the series over periods.
  std::vector<double> region_now_;
  std::vector<std::vector<double>> region_series_;
  int nx_ = 0, nz_ = 0;
  double cell_ = 0.0;
  std::vector<double> cell_now_;                   // [(q * P + k) * cells + c]
  std::vector<std::vector<double>> cell_series_;   // [q * cells + c]: per-period phase averages
  GrainState grains_;
  ContactSet contacts_;

  // Tube force: this period's per-bin sums and step counts, series [f * P + k].
  std::vector<double> force_now_;
  std::vector<long> bin_steps_;
  std::vector<std::vector<double>> force_series_;

  // Flux: previous grain-centre heights, this period's net crossings per bin, series [k].
  std::vector<double> prev_z_;
  std::vector<double> flux_now_;
  std::vector<std::vector<double>> flux_series_;
  std::vector<double> scratch_x_, scratch_z_;
};

}  // namespace vibrobed
