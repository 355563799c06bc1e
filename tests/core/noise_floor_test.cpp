// The noise floor of I (noise_floor.hpp, docs/STATISTICS.md §6) on synthetic
// crossing data: the closed forms (walk, Skellam), the structure function's
// expectation, pure diffusion and pure caging at their floor, a prescribed loop
// flow on top giving the loop's strength, grouping, and the tracker's wiring.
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
    for (long bits = 0; bits < (1L << n); ++bits) sum += std::abs(2.0 * __builtin_popcountl(static_cast<unsigned long>(bits)) - static_cast<double>(n));
    EXPECT_NEAR(WalkMeanAbs(n), sum / std::pow(2.0, static_cast<double>(n)), 1e-12) << "n = " << n;
  }
}

TEST(WalkMeanAbs, LargeWalksApproachTheGaussian) {
  // E|S_n| = sqrt(2n/pi) (1 - 1/(4n) + O(n^-2)) for even n; lgamma of ~n log n leaves
  // ~1e-16 n log n of absolute error in the exponent.
  for (long n : {1000L, 100000L, 10000000L}) {
    const auto x = static_cast<double>(n);
    const double gauss = std::sqrt(2.0 * x / std::numbers::pi);
    EXPECT_NEAR(WalkMeanAbs(n) / gauss, 1.0 - 1.0 / (4.0 * x), 1.0 / (x * x) + 1e-15 * x * std::log(x));
  }
}

// E|X - Y| by summing the two Poisson laws of mean V / 2 term by term.
double SkellamBySummation(double v) {
  const double mu = v / 2.0;
  const int terms = static_cast<int>(mu + 20.0 * std::sqrt(mu) + 40.0);
  std::vector<double> pmf(terms);
  for (int k = 0; k < terms; ++k) pmf[k] = std::exp(-mu + k * std::log(mu) - std::lgamma(k + 1.0));
  double sum = 0.0;
  for (int x = 0; x < terms; ++x) {
    for (int y = 0; y < terms; ++y) sum += std::abs(x - y) * pmf[x] * pmf[y];
  }
  return sum;
}

TEST(SkellamMeanAbs, MatchesTheLawTermByTermAndItsLimits) {
  for (double v : {0.01, 0.3, 1.0, 4.0, 30.0, 200.0}) EXPECT_NEAR(SkellamMeanAbs(v), SkellamBySummation(v), 1e-9 * (1 + v)) << v;
  EXPECT_EQ(SkellamMeanAbs(0.0), 0.0);
  EXPECT_NEAR(SkellamMeanAbs(1e-6) / 1e-6, 1.0, 1e-5);  // a net of 0 or +-1: E|N| = Var N
  // Either side of the switch to the asymptotic series at 500.
  for (double v : {499.0, 501.0, 1e4}) {
    EXPECT_NEAR(SkellamMeanAbs(v) / std::sqrt(2.0 * v / std::numbers::pi), 1.0 - 1.0 / (8.0 * v) - 3.0 / (128.0 * v * v), 1e-8);
  }
}

// Synthetic windows, period-major nets [p * faces + f].
struct Window {
  int faces = 0, periods = 0;
  std::vector<int> nets;
  std::vector<long> gross;
  double I = 0.0;
  void Finish() {
    gross.assign(faces, 0);
    I = 0.0;
    for (int f = 0; f < faces; ++f) {
      long net = 0;
      for (int p = 0; p < periods; ++p) {
        net += nets[p * faces + f];
        gross[f] += std::labs(nets[p * faces + f]);
      }
      I += static_cast<double>(std::labs(net));
    }
  }
};

// Diffusion: each period a face gets k independent fair +-1 crossings, k uniform in
// 0..2 mean_k, so that Var N(L) = mean_k L. Faces below `loop_faces` get `loop_flow`
// extra crossings of sign +1 every period (a steady loop).
Window Diffusion(int faces, int periods, int mean_k, int loop_faces, int loop_flow, std::uint64_t seed) {
  Random rng(seed);
  Window w{faces, periods, std::vector<int>(static_cast<std::size_t>(faces) * periods, 0), {}, 0.0};
  for (int p = 0; p < periods; ++p) {
    for (int f = 0; f < faces; ++f) {
      const int k = static_cast<int>(rng.Uniform() * (2 * mean_k + 1));
      int a = 0;
      for (int c = 0; c < k; ++c) a += rng.Uniform() < 0.5 ? 1 : -1;
      w.nets[p * faces + f] = a + (f < loop_faces ? loop_flow : 0);
    }
  }
  w.Finish();
  return w;
}

// Cages: a face's net is the change of an occupancy O(t), independent and uniform
// in -m..m at every strobe, so N(t) = O(t) - O(0) stays bounded: V(L) = 2 Var O for all L.
Window Cages(int faces, int periods, int m, std::uint64_t seed) {
  Random rng(seed);
  Window w{faces, periods, std::vector<int>(static_cast<std::size_t>(faces) * periods, 0), {}, 0.0};
  std::vector<int> occupancy(faces);
  auto draw = [&] { return static_cast<int>(rng.Uniform() * (2 * m + 1)) - m; };
  for (int f = 0; f < faces; ++f) occupancy[f] = draw();
  for (int p = 0; p < periods; ++p) {
    for (int f = 0; f < faces; ++f) {
      const int next = draw();
      w.nets[p * faces + f] = next - occupancy[f];
      occupancy[f] = next;
    }
  }
  w.Finish();
  return w;
}

std::vector<int> OneGroup(int faces) { return std::vector<int>(faces, 0); }

// The drift-corrected structure function of diffusion has expectation b L (1 - L / P).
TEST(StructureFunction, DiffusionHasItsAnalyticExpectation) {
  const Window w = Diffusion(4000, 40, 3, 0, 0, 5);
  const std::vector<int> lags = NoiseFloorLags(40);
  ASSERT_EQ(lags.front(), 2);
  ASSERT_EQ(lags.back(), 20);
  std::vector<double> mean(lags.size(), 0.0);
  for (int f = 0; f < w.faces; ++f) {
    const std::vector<double> v = StructureFunction(w.nets, w.faces, f, lags);
    for (std::size_t l = 0; l < lags.size(); ++l) mean[l] += v[l] / w.faces;
  }
  for (std::size_t l = 0; l < lags.size(); ++l) {
    const double expected = 3.0 * lags[l] * (1.0 - lags[l] / 40.0);
    EXPECT_NEAR(mean[l] / expected, 1.0, 0.03) << "lag " << lags[l];
  }
}

// Pure diffusion: I sits at its floor within 3 sd of I over independent windows.
TEST(NoiseFloor, PureDiffusionGivesIAtItsFloor) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Window w = Diffusion(2000, 60, 3, 0, 0, seed);
    const NoiseFloor nf = EstimateNoiseFloor(w.nets, OneGroup(w.faces), w.gross);
    ASSERT_GT(nf.floor, 0.0);
    EXPECT_NEAR(w.I, nf.floor, 3.0 * nf.sd) << "seed " << seed;
    EXPECT_LT(nf.sd / nf.floor, 0.02);
    EXPECT_LT(nf.plateau_fraction, 0.1);
  }
}

// Pure caging: the window's net is bounded, I does not grow with P. Random block
// signs would take every cage for diffusion (about 6 times too high a floor here);
// the plateau keeps the floor within the law-shape error of the Skellam form (a
// difference of two uniform occupancies is flatter than Skellam: 0.9 of E|N| at m = 1).
TEST(NoiseFloor, PureCagingGivesIAtItsFloor) {
  for (int m : {1, 2}) {
    const Window w = Cages(2000, 60, m, 11);
    const NoiseFloor nf = EstimateNoiseFloor(w.nets, OneGroup(w.faces), w.gross);
    EXPECT_NEAR(nf.floor / w.I, 1.0, 0.12) << "m = " << m;
    EXPECT_GT(nf.plateau_fraction, 0.9);
  }
}

// A steady loop over 100 of the 2000 faces, 2 crossings a period: I - floor is the
// loop's strength, less the loop faces' own noise floor (their |net| is the flow,
// their noise adds to I only at second order). Tolerance: that floor plus 3 sd.
TEST(NoiseFloor, LoopFlowOnTopGivesTheLoopStrength) {
  const int periods = 60, loop_faces = 100, loop_flow = 2;
  const Window w = Diffusion(2000, periods, 3, loop_faces, loop_flow, 7);
  const NoiseFloor nf = EstimateNoiseFloor(w.nets, OneGroup(w.faces), w.gross);
  const double loop_strength = static_cast<double>(loop_faces) * loop_flow * periods;
  const double loop_noise = loop_faces * std::sqrt(2.0 * periods * 3.0 / std::numbers::pi);
  EXPECT_NEAR(w.I - nf.floor, loop_strength, loop_noise + 3.0 * nf.sd);
  EXPECT_LT(std::abs(w.I - nf.floor - loop_strength) / loop_strength, 0.12);
  EXPECT_GT((w.I - nf.floor) / nf.sd, 10.0);
  // Without the loop the same faces are at the floor.
  const Window d = Diffusion(2000, periods, 3, 0, 0, 7);
  const NoiseFloor nd = EstimateNoiseFloor(d.nets, OneGroup(d.faces), d.gross);
  EXPECT_LT(std::abs(d.I - nd.floor), 3.0 * nd.sd);
}

// Caged and diffusing faces side by side: pooled into one group the shared shape is
// wrong for both (floor about 30 % high); in their own groups each is at its floor.
TEST(NoiseFloor, GroupsKeepCagesAndDiffusionApart) {
  const Window c = Cages(1000, 60, 2, 3), d = Diffusion(1000, 60, 3, 0, 0, 4);
  Window w{2000, 60, std::vector<int>(2000 * 60), {}, 0.0};
  for (int p = 0; p < 60; ++p) {
    for (int f = 0; f < 1000; ++f) {
      w.nets[p * 2000 + f] = c.nets[p * 1000 + f];
      w.nets[p * 2000 + 1000 + f] = d.nets[p * 1000 + f];
    }
  }
  w.Finish();
  std::vector<int> groups(2000, 0);
  for (int f = 1000; f < 2000; ++f) groups[f] = 1;
  const NoiseFloor pooled = EstimateNoiseFloor(w.nets, OneGroup(2000), w.gross);
  const NoiseFloor grouped = EstimateNoiseFloor(w.nets, groups, w.gross);
  EXPECT_GT(pooled.floor / w.I, 1.2);
  EXPECT_NEAR(grouped.floor / w.I, 1.0, 0.08);
}

// The floor is estimated from the same window as I; sd still describes how far I -
// floor scatters over independent diffusive windows (rms of (I - floor) / sd near 1:
// 1.04 measured), and the floor's mean bias is about -1 %.
TEST(NoiseFloor, ExcessScattersBySd) {
  double sum_z2 = 0.0, sum_ratio = 0.0;
  const int windows = 40;
  for (int s = 1; s <= windows; ++s) {
    const Window w = Diffusion(1000, 60, 3, 0, 0, static_cast<std::uint64_t>(100 + s));
    const NoiseFloor nf = EstimateNoiseFloor(w.nets, OneGroup(w.faces), w.gross);
    const double z = (w.I - nf.floor) / nf.sd;
    sum_z2 += z * z;
    sum_ratio += nf.floor / w.I;
  }
  const double rms = std::sqrt(sum_z2 / windows);
  EXPECT_GT(rms, 0.75);
  EXPECT_LT(rms, 1.35);
  EXPECT_NEAR(sum_ratio / windows, 1.0, 0.025);
}

TEST(NoiseFloor, TooShortAWindowHasNoFloor) {
  EXPECT_EQ(NoiseFloorLags(3), std::vector<int>{2});  // the shortest window with a floor
  const Window w = Diffusion(10, 2, 1, 0, 0, 1);
  const NoiseFloor nf = EstimateNoiseFloor(w.nets, OneGroup(10), w.gross);
  EXPECT_TRUE(std::isnan(nf.floor));
  EXPECT_TRUE(std::isnan(nf.sd));
  double walk = 0.0;
  for (long n : w.gross) walk += WalkMeanAbs(n);
  EXPECT_DOUBLE_EQ(nf.walk, walk);
}

// The tracker's wiring, with one grain on the default 15 x 23 grid of 6-cells.
SceneDef Grid() {
  SceneDef s;
  s.grains.count = 1;
  return s;
}

TEST(FlowTrackerNoise, FacesAreGroupedByDepth) {
  FlowTracker t(Grid());
  ASSERT_EQ(t.nx(), 15);
  ASSERT_EQ(t.nz(), 23);
  const std::vector<int>& g = t.face_group();
  ASSERT_EQ(g.size(), t.faces());
  const std::size_t nv = 23 * 14;
  EXPECT_EQ(g[0], 0);                    // vertical, row 0
  EXPECT_EQ(g[2 * 14], 2);               // vertical, row 2: rows 2-3 together
  EXPECT_EQ(g[14], 0);                   // vertical, row 1: rows 0-1 together
  EXPECT_EQ(g[nv], 1);                   // horizontal, between rows 0 and 1
  EXPECT_EQ(g[nv + 2 * 15], 3);          // horizontal, between rows 2 and 3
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
// next. Single-period nets are +-1 every period; over the even lags the structure
// function sees none of it.
TEST(FlowTrackerNoise, PeriodDoublingIsNotNoise) {
  FlowTracker t(Grid());
  std::vector<double> x{29.0}, z{40.0};
  t.Begin(x, z);
  for (int p = 0; p < 20; ++p) {
    x[0] = p % 2 == 0 ? 31.0 : 29.0;
    t.Track(x, z);
    t.Strobe(x, z);
  }
  EXPECT_EQ(t.period_nets().size(), 20 * t.faces());
  const NoiseFloor nf = t.EstimateFloor();
  EXPECT_EQ(t.I(), 0.0);
  EXPECT_EQ(nf.floor, 0.0);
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
  EXPECT_NEAR(nf.floor, 0.0, 1e-12);
  EXPECT_NEAR(nf.sd, 0.0, 1e-12);
  // n crossings all one way: the walk bound takes them for noise, E|S_n| < n each.
  EXPECT_DOUBLE_EQ(nf.walk, 4.0 * WalkMeanAbs(periods));
  EXPECT_LT(nf.walk, t.I());
}

}  // namespace
}  // namespace vibrobed
