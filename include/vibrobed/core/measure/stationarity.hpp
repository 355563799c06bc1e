// Stationarity and correlation-aware error bars for one measurement series
// (the strobe series of delta z, the per-period I). Method and references:
// docs/STATISTICS.md.
//
//   statistical inefficiency  g = 1 + 2 sum_{t>=1} (1 - t/N) C(t),
//   truncated where the normalised autocorrelation C(t) first drops to 0 or
//   below (after t = kMinLag), as in Chodera et al., JCTC 3, 26 (2007) and
//   pymbar's timeseries.statistical_inefficiency;
//   effective samples         N_eff = N / g;
//   standard error            sem = sd / sqrt(N_eff);
//   transient detection       t0 = argmax_t N_eff(series[t:]) (Chodera,
//                             JCTC 12, 1799 (2016));
//   drift                     the two halves of the window compared,
//                             z = (m2 - m1) / sqrt(sem1^2 + sem2^2).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace vibrobed {

// Why a window is not trusted. A bit set: 0 is a stationary window.
enum StationarityFlag : std::uint32_t {
  kStationary = 0,
  kDrift = 1u << 0,           // the window's halves disagree (|z| > kDriftZ)
  kLateTransient = 1u << 1,   // the detector puts the transient's end well inside the window
  kFewSamples = 1u << 2,      // fewer than kMinEffectiveSamples independent samples: undecided
};

struct SeriesStats {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double sd = std::numeric_limits<double>::quiet_NaN();
  double sem = std::numeric_limits<double>::quiet_NaN();  // correlation-aware
  double inefficiency = std::numeric_limits<double>::quiet_NaN();  // g >= 1
  double effective_samples = 0.0;  // N / g
  int n = 0;                       // finite samples used
};

// Mean, sd and correlation-aware sem of the finite samples of `series`.
SeriesStats CorrelatedStats(const std::vector<double>& series);

// Statistical inefficiency g of a series (>= 1; 1 for fewer than 3 samples or
// a constant series).
double StatisticalInefficiency(const std::vector<double>& series);

struct StationarityReport {
  SeriesStats window;        // over the measurement window
  int detected_transient = 0;  // samples of the whole series before equilibrium (Chodera 2016)
  double drift_z = std::numeric_limits<double>::quiet_NaN();  // halves of the window
  double halves_difference = std::numeric_limits<double>::quiet_NaN();  // mean of the second half - the first
  std::uint32_t flags = kStationary;
};

inline constexpr double kDriftZ = 3.0;               // |z| above: the halves disagree (p ~ 0.003)
inline constexpr double kMinEffectiveSamples = 6.0;  // per half-window, to decide at all
inline constexpr int kMinLag = 3;                    // lags always summed in g

// `series` is the whole series (transient included); the window starts at
// `window_start`. The late-transient flag is raised when the detected transient
// ends more than a quarter of the window after its start.
StationarityReport AssessStationarity(const std::vector<double>& series, int window_start);

// Ordinary least-squares slope of y on x with its standard error and the
// two-sided p value of "slope = 0" (Student t, n - 2 degrees of freedom).
// NaN where fewer than 3 finite pairs or x has no spread.
struct SlopeTest {
  double slope = std::numeric_limits<double>::quiet_NaN();
  double slope_se = std::numeric_limits<double>::quiet_NaN();
  double p_value = std::numeric_limits<double>::quiet_NaN();
  int n = 0;
};
SlopeTest LinearSlope(const std::vector<double>& x, const std::vector<double>& y);

// Two-sided p value of a Student t statistic with `dof` degrees of freedom.
double StudentTwoSidedP(double t, double dof);

}  // namespace vibrobed
