// The noise floor of the convection strength I (docs/STATISTICS.md §6).
//
// I = sum over faces of |net crossings| is positive even without any flow:
// diffusive back-and-forth crossings leave a net of order sqrt(crossings) on
// every face. Two estimates of that floor, from the same window:
//
// - floor (the one reported as I_noise_floor): the nets a_p of a face over P
//   blocks of the window (FlowTracker: blocks of 2 periods, the bed's own
//   period) with their signs randomised. Without a persistent flow the a_p are
//   independent and symmetric about 0, so sum_p eps_p a_p (fair signs eps_p) has
//   the distribution of the face's window net. Its variance is estimated from
//   the centred a_p, (P / (P - 1)) sum (a_p - mean)^2 = P v, so that a steady
//   flow on the face does not count as noise; by the central limit theorem
//   over the P blocks E|net| = sqrt(2 P v / pi) and Var|net| = P v (1 - 2/pi).
// - walk: each of the n gross crossings of a face an independent fair +-1 step,
//   E|S_n| in closed form. Grains rattling on a face make its crossings
//   alternate, not independent, so this overestimates the floor: an upper bound.
#pragma once

#include <limits>
#include <vector>

namespace vibrobed {

// E|S_n| of a symmetric +-1 random walk of n steps: with m = floor(n / 2),
// n C(2m, m) / 4^m for odd n and 2m C(2m, m) / 4^m for even n (0 for n = 0).
double WalkMeanAbs(long n);

struct NoiseFloor {
  double floor = std::numeric_limits<double>::quiet_NaN();  // expected I without persistent flow
  double sd = std::numeric_limits<double>::quiet_NaN();     // standard deviation of I around it
  double walk = std::numeric_limits<double>::quiet_NaN();   // random-walk bound from gross crossings
};

// Per face: the sum and the sum of squares of its nets over `periods` blocks,
// and its gross crossings over the window. NaN floor and sd with fewer than 2 blocks.
NoiseFloor EstimateNoiseFloor(const std::vector<double>& net_sum, const std::vector<double>& net_sum_sq,
                              const std::vector<long>& gross, int periods);

}  // namespace vibrobed
