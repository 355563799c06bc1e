#include "vibrobed/core/measure/stationarity.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>

namespace vibrobed {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> Finite(const std::vector<double>& series, std::size_t first = 0) {
  std::vector<double> out;
  out.reserve(series.size() > first ? series.size() - first : 0);
  for (std::size_t i = first; i < series.size(); ++i) {
    if (std::isfinite(series[i])) out.push_back(series[i]);
  }
  return out;
}

double Mean(const std::vector<double>& x) {
  double sum = 0.0;
  for (double v : x) sum += v;
  return x.empty() ? kNaN : sum / static_cast<double>(x.size());
}

// g of an all-finite series.
double Inefficiency(const std::vector<double>& x) {
  const std::size_t n = x.size();
  if (n < 3) return 1.0;
  const double mean = Mean(x);
  double var = 0.0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= static_cast<double>(n);
  // A constant series carries one sample's information per sample.
  if (!(var > 0.0)) return 1.0;
  double g = 1.0;
  for (std::size_t t = 1; t < n - 1; ++t) {
    double c = 0.0;
    for (std::size_t i = 0; i + t < n; ++i) c += (x[i] - mean) * (x[i + t] - mean);
    c /= static_cast<double>(n - t) * var;
    if (c <= 0.0 && t > static_cast<std::size_t>(kMinLag)) break;
    g += 2.0 * c * (1.0 - static_cast<double>(t) / static_cast<double>(n));
  }
  return std::max(1.0, g);
}

SeriesStats StatsOfFinite(const std::vector<double>& x) {
  SeriesStats s;
  s.n = static_cast<int>(x.size());
  if (x.empty()) return s;
  s.mean = Mean(x);
  if (x.size() < 2) return s;
  double ss = 0.0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(x.size() - 1));
  s.inefficiency = Inefficiency(x);
  s.effective_samples = static_cast<double>(x.size()) / s.inefficiency;
  s.sem = s.sd / std::sqrt(s.effective_samples);
  return s;
}

}  // namespace

double StatisticalInefficiency(const std::vector<double>& series) { return Inefficiency(Finite(series)); }

SeriesStats CorrelatedStats(const std::vector<double>& series) { return StatsOfFinite(Finite(series)); }

StationarityReport AssessStationarity(const std::vector<double>& series, int window_start) {
  StationarityReport r;
  const std::size_t start = static_cast<std::size_t>(std::max(0, window_start));
  const std::vector<double> window = Finite(series, start);
  r.window = StatsOfFinite(window);

  // Transient: the start that keeps the most independent samples (Chodera 2016),
  // searched over the whole series but never into its last quarter.
  const std::vector<double> all = Finite(series);
  double best = -1.0;
  const std::size_t last_start = all.size() * 3 / 4;
  for (std::size_t t0 = 0; t0 <= last_start && all.size() >= 4; ++t0) {
    const std::vector<double> tail(all.begin() + static_cast<std::ptrdiff_t>(t0), all.end());
    const double n_eff = static_cast<double>(tail.size()) / Inefficiency(tail);
    if (n_eff > best) {
      best = n_eff;
      r.detected_transient = static_cast<int>(t0);
    }
  }
  if (static_cast<double>(r.detected_transient) > static_cast<double>(start) + 0.25 * static_cast<double>(window.size())) {
    r.flags |= kLateTransient;
  }

  // Drift: the halves of the window, each with its own correlation-aware sem.
  const std::size_t half = window.size() / 2;
  const SeriesStats first = StatsOfFinite(std::vector<double>(window.begin(), window.begin() + static_cast<std::ptrdiff_t>(half)));
  const SeriesStats second = StatsOfFinite(std::vector<double>(window.begin() + static_cast<std::ptrdiff_t>(half), window.end()));
  if (first.effective_samples < kMinEffectiveSamples || second.effective_samples < kMinEffectiveSamples) {
    r.flags |= kFewSamples;
  }
  r.halves_difference = second.mean - first.mean;
  const double spread = std::sqrt(first.sem * first.sem + second.sem * second.sem);
  if (std::isfinite(spread) && spread > 0.0) {
    r.drift_z = (second.mean - first.mean) / spread;
  } else if (std::isfinite(first.mean) && std::isfinite(second.mean)) {
    r.drift_z = first.mean == second.mean ? 0.0 : std::copysign(INFINITY, second.mean - first.mean);
  }
  if (std::isfinite(r.drift_z) ? std::abs(r.drift_z) > kDriftZ : std::isinf(r.drift_z)) r.flags |= kDrift;
  return r;
}

double StudentTwoSidedP(double t, double dof) {
  if (!std::isfinite(t) || !(dof > 0.0)) return std::isinf(t) ? 0.0 : kNaN;
  const boost::math::students_t dist(dof);
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(t)));
}

SlopeTest LinearSlope(const std::vector<double>& x, const std::vector<double>& y) {
  SlopeTest s;
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      xs.push_back(x[i]);
      ys.push_back(y[i]);
    }
  }
  s.n = static_cast<int>(xs.size());
  if (xs.size() < 3) return s;
  const double mx = Mean(xs), my = Mean(ys);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    sxx += (xs[i] - mx) * (xs[i] - mx);
    sxy += (xs[i] - mx) * (ys[i] - my);
  }
  if (!(sxx > 0.0)) return s;
  s.slope = sxy / sxx;
  double ssr = 0.0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double e = ys[i] - my - s.slope * (xs[i] - mx);
    ssr += e * e;
  }
  const double dof = static_cast<double>(xs.size() - 2);
  s.slope_se = std::sqrt(ssr / dof / sxx);
  s.p_value = s.slope_se > 0.0 ? StudentTwoSidedP(s.slope / s.slope_se, dof) : 0.0;
  return s;
}

}  // namespace vibrobed
