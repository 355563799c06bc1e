#include "vibrobed/core/measure/noise_floor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vibrobed {

double WalkMeanAbs(long n) {
  if (n <= 0) return 0.0;
  const long half = n / 2;  // m = floor(n / 2): an odd walk ends one step past the even one
  const double m = static_cast<double>(half);
  // C(2m, m) / 4^m through lgamma: exact to rounding for any n a window can hold.
  const double central = std::exp(std::lgamma(2.0 * m + 1.0) - 2.0 * std::lgamma(m + 1.0) - 2.0 * m * std::numbers::ln2);
  return (n % 2 == 1 ? static_cast<double>(n) : 2.0 * m) * central;
}

NoiseFloor EstimateNoiseFloor(const std::vector<double>& net_sum, const std::vector<double>& net_sum_sq,
                              const std::vector<long>& gross, int periods) {
  NoiseFloor out;
  double walk = 0.0;
  for (long n : gross) walk += WalkMeanAbs(n);
  out.walk = walk;
  if (periods < 2) return out;
  const double p = periods;
  double floor = 0.0, variance = 0.0;
  for (std::size_t f = 0; f < net_sum.size() && f < net_sum_sq.size(); ++f) {
    const double centred = std::max(0.0, net_sum_sq[f] - net_sum[f] * net_sum[f] / p);
    const double window_variance = p / (p - 1.0) * centred;  // P v
    floor += std::sqrt(2.0 * window_variance / std::numbers::pi);
    variance += window_variance * (1.0 - 2.0 / std::numbers::pi);
  }
  out.floor = floor;
  out.sd = std::sqrt(variance);
  return out;
}

}  // namespace vibrobed
