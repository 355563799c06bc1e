// Correlation-aware error bars, transient detection and the drift test
// (include/vibrobed/core/measure/stationarity.hpp) against series whose answer
// is known analytically.
#include "vibrobed/core/measure/stationarity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "vibrobed/core/random.hpp"

namespace vibrobed {
namespace {

// Standard normal deviates by Box-Muller from the project's portable uniforms.
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : random_(seed) {}
  double operator()() {
    const double u1 = 1.0 - random_.Uniform();
    const double u2 = random_.Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  Random random_;
};

// x_t = phi x_{t-1} + e_t, started in its stationary distribution:
// statistical inefficiency g = (1 + phi) / (1 - phi), variance 1 / (1 - phi^2).
std::vector<double> Ar1(double phi, int n, Normal& normal) {
  std::vector<double> x(static_cast<std::size_t>(n));
  double v = normal() / std::sqrt(1.0 - phi * phi);
  for (auto& xi : x) {
    xi = v;
    v = phi * v + normal();
  }
  return x;
}

TEST(Stationarity, WhiteNoiseHasInefficiencyOne) {
  Normal normal(11);
  const auto x = Ar1(0.0, 20000, normal);
  EXPECT_NEAR(StatisticalInefficiency(x), 1.0, 0.1);
}

TEST(Stationarity, ConstantSeriesIsOneSamplePerSample) {
  const std::vector<double> x(50, 2.5);
  const SeriesStats s = CorrelatedStats(x);
  EXPECT_EQ(s.mean, 2.5);
  EXPECT_EQ(s.sem, 0.0);
  EXPECT_EQ(s.inefficiency, 1.0);
}

// On long AR(1) series g comes within 10 % of (1 + phi) / (1 - phi), and the
// estimated sem within 10 % of the true spread of the mean over realisations.
TEST(Stationarity, Ar1SemWithinTenPercentOnLongSeries) {
  for (const double phi : {0.5, 0.8, 0.9}) {
    Normal normal(1000 + static_cast<std::uint64_t>(phi * 100));
    const double g_exact = (1.0 + phi) / (1.0 - phi);
    const int n = 20000, realisations = 60;
    double g_sum = 0.0, sem_sum = 0.0, mean_sum = 0.0, mean_sq = 0.0;
    for (int r = 0; r < realisations; ++r) {
      const SeriesStats s = CorrelatedStats(Ar1(phi, n, normal));
      g_sum += s.inefficiency;
      sem_sum += s.sem;
      mean_sum += s.mean;
      mean_sq += s.mean * s.mean;
    }
    const double g_mean = g_sum / realisations;
    const double sem_mean = sem_sum / realisations;
    // Exact sem of the mean of an AR(1) of this length (the sum over all lags).
    const double var = 1.0 / (1.0 - phi * phi);
    double sum = 1.0;
    for (int t = 1; t < n; ++t) sum += 2.0 * (1.0 - static_cast<double>(t) / n) * std::pow(phi, t);
    const double sem_exact = std::sqrt(var * sum / n);
    EXPECT_NEAR(g_mean / g_exact, 1.0, 0.10) << "phi " << phi;
    EXPECT_NEAR(sem_mean / sem_exact, 1.0, 0.10) << "phi " << phi;
    // And the realisations scatter as the exact sem says (a looser check: 60 samples).
    const double spread = std::sqrt(mean_sq / realisations - std::pow(mean_sum / realisations, 2));
    EXPECT_NEAR(spread / sem_exact, 1.0, 0.25) << "phi " << phi;
  }
}

// The naive sem (g = 1) would be sqrt(19) = 4.4 times too small at phi = 0.9.
TEST(Stationarity, CorrelatedSemIsLargerThanNaive) {
  Normal normal(7);
  const auto x = Ar1(0.9, 5000, normal);
  const SeriesStats s = CorrelatedStats(x);
  EXPECT_GT(s.sem / (s.sd / std::sqrt(5000.0)), 3.5);
}

TEST(Stationarity, StationarySeriesIsNotFlagged) {
  int flagged = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    Normal normal(300 + seed);
    const auto x = Ar1(0.5, 120, normal);
    const StationarityReport r = AssessStationarity(x, 10);
    if (r.flags & kDrift) ++flagged;
  }
  // |z| > 3 has p ~ 0.003 for independent halves; allow for short-series noise.
  EXPECT_LE(flagged, 2);
}

TEST(Stationarity, StepInTheMeanIsFlaggedAsDrift) {
  Normal normal(5);
  auto x = Ar1(0.5, 120, normal);
  for (std::size_t i = 60; i < x.size(); ++i) x[i] += 3.0;  // 3 sd of the noise after the middle
  const StationarityReport r = AssessStationarity(x, 0);
  EXPECT_TRUE(r.flags & kDrift) << "drift z " << r.drift_z;
  EXPECT_GT(r.drift_z, kDriftZ);
}

TEST(Stationarity, TransientIsDetectedAndFlaggedWhenItReachesIntoTheWindow) {
  Normal normal(9);
  auto x = Ar1(0.3, 200, normal);
  // An exponential relaxation (time constant 25 samples), 10 noise sd deep.
  for (std::size_t i = 0; i < x.size(); ++i) x[i] -= 10.0 * std::exp(-static_cast<double>(i) / 25.0);
  const StationarityReport early = AssessStationarity(x, 5);
  EXPECT_GE(early.detected_transient, 40) << early.detected_transient;
  EXPECT_LE(early.detected_transient, 140) << early.detected_transient;
  EXPECT_TRUE(early.flags & kLateTransient);
  const StationarityReport late = AssessStationarity(x, 150);
  EXPECT_FALSE(late.flags & kLateTransient);
}

TEST(Stationarity, TooShortAWindowIsUndecided) {
  const std::vector<double> x = {1.0, 2.0, 1.5, 1.2, 0.8, 1.1};
  EXPECT_TRUE(AssessStationarity(x, 0).flags & kFewSamples);
}

TEST(Stationarity, SlopeOfAnExactLineHasZeroError) {
  const std::vector<double> x = {1, 2, 3, 4, 5};
  const std::vector<double> y = {3, 5, 7, 9, 11};
  const SlopeTest s = LinearSlope(x, y);
  EXPECT_DOUBLE_EQ(s.slope, 2.0);
  EXPECT_EQ(s.slope_se, 0.0);
  EXPECT_EQ(s.p_value, 0.0);
}

TEST(Stationarity, SlopeSignificanceFollowsStudentT) {
  // Textbook values: t = 2.776 at 4 dof is the two-sided 5 % point.
  EXPECT_NEAR(StudentTwoSidedP(2.776445, 4.0), 0.05, 1e-5);
  EXPECT_NEAR(StudentTwoSidedP(0.0, 6.0), 1.0, 1e-12);
  // Uncorrelated noise: the slope is not significant in most realisations.
  int significant = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    Normal normal(seed + 77);
    std::vector<double> x(8), y(8);
    for (int i = 0; i < 8; ++i) {
      x[static_cast<std::size_t>(i)] = normal();
      y[static_cast<std::size_t>(i)] = normal();
    }
    if (LinearSlope(x, y).p_value < 0.05) ++significant;
  }
  EXPECT_GE(significant, 1);
  EXPECT_LE(significant, 12);
}

}  // namespace
}  // namespace vibrobed
