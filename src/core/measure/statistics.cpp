#include "vibrobed/core/measure/statistics.hpp"

#include <cmath>
#include <limits>

namespace vibrobed {

SampleStats Describe(const std::vector<double>& samples) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  int n = 0;
  for (double s : samples) {
    if (std::isfinite(s)) {
      sum += s;
      ++n;
    }
  }
  if (n == 0) return {kNaN, kNaN, kNaN, 0};
  const double mean = sum / n;
  if (n < 2) return {mean, kNaN, kNaN, n};
  double ss = 0.0;
  for (double s : samples) {
    if (std::isfinite(s)) ss += (s - mean) * (s - mean);
  }
  const double sd = std::sqrt(ss / (n - 1));
  return {mean, sd, sd / std::sqrt(static_cast<double>(n)), n};
}

MeanSem BlockMean(const std::vector<double>& series, int block) {
  std::vector<double> finite;
  for (double s : series) {
    if (std::isfinite(s)) finite.push_back(s);
  }
  const SampleStats all = Describe(finite);
  std::vector<double> means;
  if (block < 1) block = 1;
  for (std::size_t start = 0; start + block <= finite.size(); start += block) {
    double sum = 0.0;
    for (int k = 0; k < block; ++k) sum += finite[start + k];
    means.push_back(sum / block);
  }
  const SampleStats blocks = Describe(means);
  return {all.mean, blocks.sem, all.n};
}

}  // namespace vibrobed
