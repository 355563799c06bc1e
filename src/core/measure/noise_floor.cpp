#include "vibrobed/core/measure/noise_floor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vibrobed {
namespace {

// Least squares of y = a r_a + b r_b with a, b >= 0 (two unknowns: the corners by hand).
void FitPlateauAndDiffusion(const std::vector<double>& y, const std::vector<double>& ra, const std::vector<double>& rb,
                            double& a, double& b) {
  double saa = 0, sab = 0, sbb = 0, say = 0, sby = 0;
  for (std::size_t l = 0; l < y.size(); ++l) {
    saa += ra[l] * ra[l];
    sab += ra[l] * rb[l];
    sbb += rb[l] * rb[l];
    say += ra[l] * y[l];
    sby += rb[l] * y[l];
  }
  const double det = saa * sbb - sab * sab;
  a = det > 0 ? (say * sbb - sby * sab) / det : 0.0;
  b = det > 0 ? (sby * saa - say * sab) / det : 0.0;
  if (a < 0 || det <= 0) {
    a = 0;
    b = sbb > 0 ? std::max(0.0, sby / sbb) : 0.0;
  } else if (b < 0) {
    b = 0;
    a = saa > 0 ? std::max(0.0, say / saa) : 0.0;
  }
}

}  // namespace

double WalkMeanAbs(long n) {
  if (n <= 0) return 0.0;
  const long half = n / 2;  // m = floor(n / 2): an odd walk ends one step past the even one
  const double m = static_cast<double>(half);
  // C(2m, m) / 4^m through lgamma: exact to rounding for any n a window can hold.
  const double central = std::exp(std::lgamma(2.0 * m + 1.0) - 2.0 * std::lgamma(m + 1.0) - 2.0 * m * std::numbers::ln2);
  return (n % 2 == 1 ? static_cast<double>(n) : 2.0 * m) * central;
}

double SkellamMeanAbs(double variance) {
  if (!(variance > 0.0)) return 0.0;
  const double v = variance;
  // e^-v I_nu(v) is computed unscaled: I_0(v) overflows past v ~ 700. Beyond 500
  // the asymptotic sqrt(2v/pi) (1 - 1/(8v) - 3/(128v^2)) is exact to 1e-9 relative.
  if (v > 500.0) return std::sqrt(2.0 * v / std::numbers::pi) * (1.0 - 1.0 / (8.0 * v) - 3.0 / (128.0 * v * v));
  return v * std::exp(-v) * (std::cyl_bessel_i(0.0, v) + std::cyl_bessel_i(1.0, v));
}

std::vector<int> NoiseFloorLags(std::size_t periods) {
  std::vector<int> lags;
  if (periods <= kNoiseFloorMinLag) return lags;  // fewer than two windows of the shortest lag
  // Even lags only: with the bed's 2T motion, odd and even lags see different phases.
  // Short windows keep the shortest lag; with one lag the fit cannot tell a plateau
  // from diffusion and takes diffusion, the larger floor.
  const std::size_t longest = std::max(kNoiseFloorMinLag, periods / 2);
  for (std::size_t lag = kNoiseFloorMinLag; lag <= longest; lag += 2) lags.push_back(static_cast<int>(lag));
  return lags;
}

std::vector<double> StructureFunction(const std::vector<int>& period_nets, std::size_t faces, std::size_t face,
                                      const std::vector<int>& lags) {
  const std::size_t periods = faces > 0 ? period_nets.size() / faces : 0;
  std::vector<double> cumulative(periods + 1, 0.0), out(lags.size(), 0.0);
  for (std::size_t t = 0; t < periods; ++t) cumulative[t + 1] = cumulative[t] + period_nets[t * faces + face];
  const double drift = periods > 0 ? cumulative[periods] / static_cast<double>(periods) : 0.0;
  for (std::size_t l = 0; l < lags.size(); ++l) {
    const auto lag = static_cast<std::size_t>(lags[l]);
    double sum_sq = 0.0;
    for (std::size_t t = 0; t + lag <= periods; ++t) {
      const double d = cumulative[t + lag] - cumulative[t] - drift * static_cast<double>(lag);
      sum_sq += d * d;
    }
    out[l] = sum_sq / static_cast<double>(periods - lag + 1);
  }
  return out;
}

NoiseFloor EstimateNoiseFloor(const std::vector<int>& period_nets, const std::vector<int>& face_group,
                              const std::vector<long>& gross) {
  NoiseFloor out;
  double walk = 0.0;
  for (long n : gross) walk += WalkMeanAbs(n);
  out.walk = walk;
  const std::size_t faces = face_group.size();
  const std::size_t periods = faces > 0 ? period_nets.size() / faces : 0;
  const std::vector<int> lags = NoiseFloorLags(periods);
  if (lags.empty()) return out;
  const std::size_t nl = lags.size();
  const double p = static_cast<double>(periods);

  // Per face its structure function; per group their sum.
  const int groups = faces > 0 ? *std::max_element(face_group.begin(), face_group.end()) + 1 : 0;
  std::vector<double> shortest(faces), pooled(static_cast<std::size_t>(groups) * nl, 0.0);
  for (std::size_t f = 0; f < faces; ++f) {
    const std::vector<double> v = StructureFunction(period_nets, faces, f, lags);
    shortest[f] = v[0];
    for (std::size_t l = 0; l < nl; ++l) pooled[static_cast<std::size_t>(face_group[f]) * nl + l] += v[l];
  }
  // Expected drift-corrected structure function of a plateau a (a caged net, N(t) = O(t) - O(0))
  // and of a diffusion b L, over overlapping windows of one record of P periods.
  std::vector<double> ra(nl), rb(nl);
  for (std::size_t l = 0; l < nl; ++l) {
    const double lag = lags[l], x = lag / p;
    ra[l] = 1.0 + x * x - 2.0 * x / (p - lag + 1.0);
    rb[l] = lag * (1.0 - x);
  }
  // Per group: the window's variance a + b P, shared among its faces as their shortest lag.
  std::vector<double> window(static_cast<std::size_t>(groups), 0.0), shortest_sum(window.size(), 0.0);
  double plateau = 0.0, total = 0.0;
  for (std::size_t g = 0; g < window.size(); ++g) {
    const std::vector<double> y(pooled.begin() + static_cast<long>(g * nl), pooled.begin() + static_cast<long>((g + 1) * nl));
    double a = 0, b = 0;
    FitPlateauAndDiffusion(y, ra, rb, a, b);
    window[g] = a + b * p;
    plateau += a;
    total += window[g];
  }
  for (std::size_t f = 0; f < faces; ++f) shortest_sum[static_cast<std::size_t>(face_group[f])] += shortest[f];
  double floor = 0.0, variance = 0.0;
  for (std::size_t f = 0; f < faces; ++f) {
    const auto g = static_cast<std::size_t>(face_group[f]);
    const double v = shortest_sum[g] > 0 ? window[g] * shortest[f] / shortest_sum[g] : 0.0;
    const double mean_abs = SkellamMeanAbs(v);
    floor += mean_abs;
    variance += std::max(0.0, v - mean_abs * mean_abs);
  }
  out.floor = floor;
  out.sd = std::sqrt(variance);
  out.plateau_fraction = total > 0 ? plateau / total : 0.0;  // no noise at all: none of it caged
  return out;
}

}  // namespace vibrobed
