// The noise floor of the convection strength I (docs/STATISTICS.md §6).
//
// I = sum over faces of |net crossings| is positive even without any flow:
// diffusive back-and-forth crossings leave a net of order sqrt(crossings) on
// every face. Two estimates of that floor, from the same window:
//
// - floor (the one reported as I_noise_floor): what I would be over the window
//   if no face had a persistent flow. A face's cumulative net N(t) (t in periods)
//   is flow J t plus noise, and the noise's variance over a lag L, V(L), is
//   measured by the drift-corrected structure function (StructureFunction). Grains
//   diffusing past a face make V grow as b L; grains rattling in a cage next to it
//   make N a bounded occupancy change, V a plateau a. The window's null variance
//   V(P) = a + b P is what matters, and the old estimate (block nets with random
//   signs, P/L blocks of lag L) takes every cage for diffusion: in caged synthetic
//   data it came out 6 times too high, I "below its floor". a and b are fitted to
//   the structure function pooled over a group of faces (faces of one depth,
//   FlowTracker), with the exact expectation of the drift-corrected estimator for
//   each term; each face gets the group's V(P) in proportion to its own V at the
//   shortest lag, and E|net| of the Skellam law of that variance (exact for
//   Poisson crossings, V at low counts, sqrt(2 V / pi) at high).
// - walk: each of the n gross crossings of a face an independent fair +-1 step,
//   E|S_n| in closed form. Grains rattling on a face make its crossings
//   alternate, not independent, so this overestimates the floor: an upper bound.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace vibrobed {

// E|S_n| of a symmetric +-1 random walk of n steps: with m = floor(n / 2),
// n C(2m, m) / 4^m for odd n and 2m C(2m, m) / 4^m for even n (0 for n = 0).
double WalkMeanAbs(long n);

// E|X - Y| for X, Y independent Poisson of mean V / 2 (the Skellam law of variance V):
// V e^-V (I_0(V) + I_1(V)). V for small V (the net is 0 or +-1), sqrt(2 V / pi) for large.
double SkellamMeanAbs(double variance);

// The smallest lag of the structure function, in periods.
inline constexpr std::size_t kNoiseFloorMinLag = 2;

// The lags of the structure function for a window of `periods`: even, kNoiseFloorMinLag ..
// max(kNoiseFloorMinLag, periods / 2); none for periods <= kNoiseFloorMinLag.
std::vector<int> NoiseFloorLags(std::size_t periods);

// One face's drift-corrected structure function: for each lag L, the mean over
// t = 0 .. P - L of (N(t + L) - N(t) - L N(P) / P)^2, N the face's cumulative net.
std::vector<double> StructureFunction(const std::vector<int>& period_nets, std::size_t faces, std::size_t face,
                                      const std::vector<int>& lags);

struct NoiseFloor {
  double floor = std::numeric_limits<double>::quiet_NaN();  // expected I without persistent flow
  double sd = std::numeric_limits<double>::quiet_NaN();     // standard deviation of I around it
  double walk = std::numeric_limits<double>::quiet_NaN();   // random-walk bound from gross crossings
  double plateau_fraction = std::numeric_limits<double>::quiet_NaN();  // caged share of the window variance (0: no noise)
};

// Per closed period every face's net ([p * faces + f]); per face its group (faces of
// one group share the shape of their structure function: FlowTracker groups by depth)
// and its gross crossings over the window. NaN floor and sd for kNoiseFloorMinLag periods or fewer.
NoiseFloor EstimateNoiseFloor(const std::vector<int>& period_nets, const std::vector<int>& face_group,
                              const std::vector<long>& gross);

}  // namespace vibrobed
