// The noise floor of I (noise_floor.hpp, docs/STATISTICS.md §6) on synthetic
// crossing data: the closed form of the walk, pure diffusion at its floor, a
// prescribed loop flow on top giving the loop's strength, and the tracker's wiring.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "vibrobed/core/measure/flow_tracker.hpp"
#include "vibrobed/core/measure/noise_floor.hpp"
#include "vibrobed/core/random.hpp"
#include "vibrobed/core/scene_def.hpp"

namespace vibrobed {
namespace {

TEST(WalkMeanAbs, SmallWalksByEnumeration) {
  // Enumerate all 2^n sign sequences for n <= 16.
  for (long n = 0; n <= 16; ++n) {
    double sum = 0.0;
    for (long bits = 0; bits < (1L << n); ++bits) sum += std::abs(2.0 * __builtin_popcountl(bits) - n);
    EXPECT_NEAR(WalkMeanAbs(n), sum / std::pow(2.0, n), 1e-12) << "n = " << n;
  }
}

TEST(WalkMeanAbs, LargeWalksApproachTheGaussian) {
  // E|S_n| = sqrt(2n/pi) (1 - 1/(4n) + O(n^-2)) for even n; lgamma of ~n log n leaves
  // ~1e-16 n log n of absolute error in the exponent.
  for (long n : {1000L, 100000L, 10000000L}) {
    const double gauss = std::sqrt(2.0 * n / std::numbers::pi);
    EXPECT_NEAR(WalkMeanAbs(n) / gauss, 1.0 - 1.0 / (4.0 * n), 1.0 / (n * static_cast<double>(n)) + 1e-15 * n * std::log(n));
  }
}

// Synthetic window: `faces` faces over `periods` periods. Each period a face gets
// k independent fair +-1 crossings, k uniform in 0..2 * mean_k; faces in `loop`
// get `loop_flow` extra crossings of sign +1 every period (a steady loop).
struct Synthetic {
  std::vector<double> sum, sum_sq;
  std::vector<long> gross;
  double I = 0.0, loop_strength = 0.0;
};
Synthetic Make(int faces, int periods, int mean_k, int loop_faces, int loop_flow, std::uint64_t seed) {
  Random rng(seed);
  Synthetic s;
  s.sum.assign(faces, 0.0);
  s.sum_sq.assign(faces, 0.0);
  s.gross.assign(faces, 0);
  for (int f = 0; f < faces; ++f) {
    for (int p = 0; p < periods; ++p) {
      const int k = static_cast<int>(rng.Uniform() * (2 * mean_k + 1));
      long a = 0;
      for (int c = 0; c < k; ++c) a += rng.Uniform() < 0.5 ? 1 : -1;
      s.gross[f] += k;
      if (f < loop_faces) {
        a += loop_flow;
        s.gross[f] += loop_flow;
      }
      s.sum[f] += a;
      s.sum_sq[f] += static_cast<double>(a * a);
    }
    s.I += std::abs(s.sum[f]);
  }
  s.loop_strength = static_cast<double>(loop_faces) * loop_flow * periods;
  return s;
}

// Pure diffusion: I sits at its floor within 3 sd of I (sd from the estimate
// itself, ~1.7 % of the floor for 2000 faces) over independent windows.
TEST(NoiseFloor, PureDiffusionGivesIAtItsFloor) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Synthetic s = Make(2000, 60, 3, 0, 0, seed);
    const NoiseFloor nf = EstimateNoiseFloor(s.sum, s.sum_sq, s.gross, 60);
    ASSERT_GT(nf.floor, 0.0);
    EXPECT_NEAR(s.I, nf.floor, 3.0 * nf.sd) << "seed " << seed;
    EXPECT_LT(nf.sd / nf.floor, 0.02);
    // Independent crossings: the walk bound is the same floor (to the Gaussian's accuracy).
    EXPECT_NEAR(nf.walk, nf.floor, 0.02 * nf.floor);
  }
}

// A steady loop over 100 of the 2000 faces, 2 crossings a period: I - floor is
// the loop's strength, less the loop faces' own noise floor (their |net| is the
// flow, their noise adds to I only at second order). Tolerance: that floor plus 3 sd.
TEST(NoiseFloor, LoopFlowOnTopGivesTheLoopStrength) {
  const int periods = 60, loop_faces = 100;
  const Synthetic s = Make(2000, periods, 3, loop_faces, 2, 7);
  const NoiseFloor nf = EstimateNoiseFloor(s.sum, s.sum_sq, s.gross, periods);
  // Per-period variance of a face: E k = 3 fair steps.
  const double loop_noise = loop_faces * std::sqrt(2.0 * periods * 3.0 / std::numbers::pi);
  EXPECT_NEAR(s.I - nf.floor, s.loop_strength, loop_noise + 3.0 * nf.sd);
  EXPECT_LT(std::abs(s.I - nf.floor - s.loop_strength) / s.loop_strength, 0.12);
  // The excess is significant: > 10 sd.
  EXPECT_GT((s.I - nf.floor) / nf.sd, 10.0);
  // Without the loop the same faces are at the floor.
  const Synthetic d = Make(2000, periods, 3, 0, 0, 7);
  const NoiseFloor nd = EstimateNoiseFloor(d.sum, d.sum_sq, d.gross, periods);
  EXPECT_LT(std::abs(d.I - nd.floor), 3.0 * nd.sd);
}

TEST(NoiseFloor, OnePeriodHasNoFloor) {
  const NoiseFloor nf = EstimateNoiseFloor({1.0}, {1.0}, {1}, 1);
  EXPECT_TRUE(std::isnan(nf.floor));
  EXPECT_TRUE(std::isnan(nf.sd));
  EXPECT_DOUBLE_EQ(nf.walk, 1.0);
}

// The tracker's wiring, with one grain on the default 15 x 23 grid of 6-cells.
SceneDef Grid() {
  SceneDef s;
  s.grains.count = 1;
  return s;
}

// A grain rattling across one face 10 times a period: many gross crossings, no
// persistent net. The floor is 0 (every period's net is 0), the walk bound is not.
TEST(FlowTrackerNoise, RattlingGrainHasNoFloorButAWalkBound) {
  FlowTracker t(Grid());
  std::vector<double> x{29.0}, z{40.0};
  t.Begin(x, z);
  for (int p = 0; p < 20; ++p) {
    for (int r = 0; r < 10; ++r) {
      x[0] = 31.0;  // cell 5
      t.Track(x, z);
      x[0] = 29.0;  // back to cell 4
      t.Track(x, z);
    }
    t.Strobe(x, z);
  }
  const NoiseFloor nf = t.EstimateFloor();
  EXPECT_EQ(t.I(), 0.0);
  EXPECT_EQ(nf.floor, 0.0);
  EXPECT_DOUBLE_EQ(nf.walk, WalkMeanAbs(400));
}

// The bed's 2T motion: a grain pushed over a face in one period and back in the
// next. Single periods would see a net of +-1 every period (a floor of
// sqrt(2 P / pi)); the tracker's blocks of two periods see none.
TEST(FlowTrackerNoise, PeriodDoublingIsNotNoise) {
  FlowTracker t(Grid());
  std::vector<double> x{29.0}, z{40.0};
  t.Begin(x, z);
  for (int p = 0; p < 20; ++p) {
    x[0] = p % 2 == 0 ? 31.0 : 29.0;
    t.Track(x, z);
    t.Strobe(x, z);
  }
  ASSERT_EQ(FlowTracker::kFloorBlockPeriods, 2u);
  const NoiseFloor nf = t.EstimateFloor();
  EXPECT_EQ(t.I(), 0.0);
  EXPECT_EQ(nf.floor, 0.0);
  // An odd window: the last period is a block of its own, and now the floor sees it.
  x[0] = 31.0;
  t.Track(x, z);
  t.Strobe(x, z);
  EXPECT_GT(t.EstimateFloor().floor, 0.0);
}

// A grain going once round a 2 x 2 block of cells every period: I = 4 faces x
// periods, and the floor is 0 (the same net every period).
TEST(FlowTrackerNoise, SteadyLoopIsAllSignal) {
  FlowTracker t(Grid());
  std::vector<double> x{27.0}, z{39.0};
  t.Begin(x, z);
  const double path[][2] = {{33.0, 39.0}, {33.0, 45.0}, {27.0, 45.0}, {27.0, 39.0}};
  const int periods = 12;
  for (int p = 0; p < periods; ++p) {
    for (const auto& q : path) {
      x[0] = q[0];
      z[0] = q[1];
      t.Track(x, z);
    }
    t.Strobe(x, z);
  }
  const NoiseFloor nf = t.EstimateFloor();
  EXPECT_EQ(t.I(), 4.0 * periods);
  EXPECT_EQ(nf.floor, 0.0);
  EXPECT_EQ(nf.sd, 0.0);
  // n crossings all one way: the walk bound takes them for noise, E|S_n| < n each.
  EXPECT_DOUBLE_EQ(nf.walk, 4.0 * WalkMeanAbs(periods));
  EXPECT_LT(nf.walk, t.I());
}

}  // namespace
}  // namespace vibrobed
