// Measurements on hand-built configurations and scripted trajectories (docs/MODEL.md §7):
// surface levels z_i, z_o and their fractional-rank rule; the cell flow tracker
// (signed face crossings, I, gross crossings, flow and displacement fields);
// the vessel frame against the lab frame at the strobes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/measure/flow_tracker.hpp"
#include "vibrobed/core/measure/statistics.hpp"
#include "vibrobed/core/measure/surface_level.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

// Heights 1..20 in a scrambled order.
std::vector<double> OneToTwenty() {
  std::vector<double> h;
  for (int k = 1; k <= 20; ++k) h.push_back(k);
  std::mt19937 rng(4);
  std::shuffle(h.begin(), h.end(), rng);
  return h;
}

TEST(SurfaceHeight, FractionalRankRule) {
  // Sorted descending h1 = 20, h2 = 19, ...; rank r = (m + 1) / 2.
  struct Case {
    double m, expected;
  };
  const Case cases[] = {
      {3, 19.0},     // r = 2: h2
      {4, 18.5},     // r = 2.5: (h2 + h3) / 2
      {5, 18.0},     // r = 3: h3
      {10, 15.5},    // r = 5.5: (h5 + h6) / 2
      {11, 15.0},    // r = 6: h6
      {12, 14.5},    // r = 6.5: (h6 + h7) / 2
      {15, 13.0},    // r = 8: h8 (no tube, Dv = 90)
      {1, 20.0},     // r = 1: the top grain
      {4.5, 18.25},  // r = 2.75: 0.25 h2 + 0.75 h3
  };
  for (const Case& c : cases) {
    std::vector<double> h = OneToTwenty();
    EXPECT_DOUBLE_EQ(SurfaceHeight(h, c.m), c.expected) << "m = " << c.m;
  }
  // Too few grains for the rank: NaN.
  std::vector<double> two = {5.0, 7.0};
  EXPECT_TRUE(std::isnan(SurfaceHeight(two, 4)));  // r = 2.5 needs h3
  EXPECT_DOUBLE_EQ(SurfaceHeight(two, 3), 5.0);    // r = 2 needs h2 only
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(SurfaceHeight(none, 1)));
}

TEST(SurfaceLevels, GrainsAcrossTheSections) {
  for (double dc : {18.0, 24.0, 30.0}) {
    const SceneDef s = scenes::Maeno1995(5, 3, dc);
    EXPECT_DOUBLE_EQ(GrainsAcross(s, dc), dc / 6.0);                  // m_i = 3, 4, 5
    EXPECT_DOUBLE_EQ(GrainsAcross(s, 90.0 - dc), (90.0 - dc) / 6.0);  // m_o = 12, 11, 10
  }
}

// Inside: 10 grains at x = 45 (spread across the tube), z = 100, 95, ..., 55.
// Outside: 20 grains at x = 10 / 80, z = 90, 86, ..., 14; one on a tube column's
// centre line at z = 200 (|x - Dv/2| = Dc/2 is outside); one inside the tube's
// x range but below its foot (z = 44), also outside.
void HandBuiltBed(double dc, std::vector<double>& x, std::vector<double>& z) {
  x.clear();
  z.clear();
  for (int k = 0; k < 10; ++k) {
    x.push_back(45.0 + (k % 3 - 1) * 0.4 * dc);
    z.push_back(100.0 - 5.0 * k);
  }
  for (int k = 0; k < 20; ++k) {
    x.push_back(k % 2 == 0 ? 10.0 : 80.0);
    z.push_back(90.0 - 4.0 * k);
  }
  x.push_back(45.0 + dc / 2);
  z.push_back(200.0);
  x.push_back(45.0);
  z.push_back(44.0);
}

TEST(SurfaceLevels, HandBuiltBedsWithTube) {
  struct Case {
    double dc, z_inside, z_outside;
  };
  // Inside sorted: 100, 95, 90, ...; outside sorted: 200, 90, 86, 82, 78, 74, 70, ...
  const Case cases[] = {
      {18.0, 95.0, 72.0},  // m_i = 3: h2;          m_o = 12: (h6 + h7) / 2 = (74 + 70) / 2
      {24.0, 92.5, 74.0},  // m_i = 4: (h2 + h3)/2; m_o = 11: h6
      {30.0, 90.0, 76.0},  // m_i = 5: h3;          m_o = 10: (h5 + h6) / 2 = (78 + 74) / 2
  };
  for (const Case& c : cases) {
    const SceneDef s = scenes::Maeno1995(5, 3, c.dc);
    std::vector<double> x, z;
    HandBuiltBed(c.dc, x, z);
    const SurfaceLevels levels = MeasureSurfaceLevels(s, x, z);
    EXPECT_DOUBLE_EQ(levels.z_inside, c.z_inside) << "Dc " << c.dc;
    EXPECT_DOUBLE_EQ(levels.z_outside, c.z_outside) << "Dc " << c.dc;
    EXPECT_DOUBLE_EQ(levels.delta_z, c.z_inside - c.z_outside) << "Dc " << c.dc;

    // The World overload measures the centre sub-particles in the lab frame.
    SceneDef sw = s;
    sw.grains.count = static_cast<int>(x.size());
    World world(sw);
    for (std::size_t g = 0; g < x.size(); ++g)
      world.PlaceGrain(static_cast<int>(g), x[g], z[g], 0.4 * static_cast<double>(g), 0, 0);
    const SurfaceLevels from_world = MeasureSurfaceLevels(world);
    EXPECT_DOUBLE_EQ(from_world.z_inside, c.z_inside);
    EXPECT_DOUBLE_EQ(from_world.z_outside, c.z_outside);
  }
}

TEST(SurfaceLevels, WithoutTubeAllGrainsPoolWithFifteenAcross) {
  const SceneDef s = scenes::Maeno1995NoTube();
  std::vector<double> x, z;
  HandBuiltBed(30.0, x, z);
  // All 32 heights: 200, 100, 95, 90, 90, 86, 85, 82, ... ; m = 15: r = 8.
  std::vector<double> sorted = z;
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  const SurfaceLevels levels = MeasureSurfaceLevels(s, x, z);
  EXPECT_DOUBLE_EQ(levels.z_outside, sorted[7]);
  EXPECT_DOUBLE_EQ(levels.z_outside, 82.0);
  EXPECT_TRUE(std::isnan(levels.z_inside));
  EXPECT_TRUE(std::isnan(levels.delta_z));
}

TEST(Statistics, BlockMeanAndDescribe) {
  const std::vector<double> s = {1, 3, 2, 4, 10, 12, 11, 13, std::nan("")};
  const MeanSem m = BlockMean(s, 4);
  EXPECT_EQ(m.n, 8);
  EXPECT_DOUBLE_EQ(m.mean, 7.0);
  // Block means 2.5 and 11.5: sd = 9 / sqrt 2, sem = sd / sqrt 2 = 4.5.
  EXPECT_DOUBLE_EQ(m.sem, 4.5);
  EXPECT_TRUE(std::isnan(BlockMean({1, 2, 3}, 4).sem));
  const SampleStats d = Describe({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_DOUBLE_EQ(d.mean, 5.0);
  EXPECT_NEAR(d.sd, std::sqrt(32.0 / 7.0), 1e-14);
}

// ---- Flow tracker on scripted trajectories (cells of 6, 15 x 23) ----

struct Script {
  FlowTracker tracker;
  std::vector<double> x, z;
  explicit Script(double x0, double z0) : tracker(scenes::Maeno1995()), x{x0}, z{z0} { tracker.Begin(x, z); }
  void Go(double x1, double z1) {
    x[0] = x1;
    z[0] = z1;
    tracker.Track(x, z);
  }
  void Strobe() { tracker.Strobe(x, z); }
  long V(int i, int j) const { return tracker.vertical_faces()[j * (tracker.nx() - 1) + i]; }  // face i|i+1, row j
  long H(int i, int j) const { return tracker.horizontal_faces()[j * tracker.nx() + i]; }      // face j|j+1, column i
  long NonZeroFaces() const {
    long n = 0;
    for (long f : tracker.vertical_faces()) n += f != 0;
    for (long f : tracker.horizontal_faces()) n += f != 0;
    return n;
  }
};

TEST(FlowTracker, GridOfTheSpec) {
  FlowTracker t(scenes::Maeno1995());
  EXPECT_EQ(t.nx(), 15);
  EXPECT_EQ(t.nz(), 23);
  EXPECT_DOUBLE_EQ(t.cell_size(), 6.0);
  EXPECT_EQ(t.vertical_faces().size(), 23u * 14u);
  EXPECT_EQ(t.horizontal_faces().size(), 22u * 15u);
}

TEST(FlowTracker, BackAndForthIsNoNetFluxButGrossCrossings) {
  Script s(5.9, 3.0);
  for (int k = 0; k < 10; ++k) {
    s.Go(6.1, 3.0);
    s.Go(5.9, 3.0);
  }
  s.Strobe();
  EXPECT_EQ(s.tracker.I(), 0.0);
  EXPECT_EQ(s.V(0, 0), 0);
  ASSERT_EQ(s.tracker.I_per_period().size(), 1u);
  EXPECT_EQ(s.tracker.I_per_period()[0], 0.0);
  EXPECT_EQ(s.tracker.gross_per_period()[0], 20.0);
  // Half a trip more: net +1 through the face between cells 0 and 1.
  s.Go(6.1, 3.0);
  s.Strobe();
  EXPECT_EQ(s.V(0, 0), 1);
  EXPECT_EQ(s.tracker.I(), 1.0);
  EXPECT_EQ(s.tracker.I_per_period()[1], 1.0);
  EXPECT_EQ(s.tracker.gross_per_period()[1], 1.0);
  // Moving within a cell crosses nothing.
  s.Go(11.9, 0.1);
  s.Go(6.0, 5.99);
  s.Strobe();
  EXPECT_EQ(s.tracker.gross_per_period()[2], 0.0);
}

TEST(FlowTracker, ClosedLoopOfFourCells) {
  // Counter-clockwise round cells (0,0) -> (1,0) -> (1,1) -> (0,1) -> (0,0), twice,
  // strobing after each loop.
  Script s(3.0, 3.0);
  for (int loop = 0; loop < 2; ++loop) {
    s.Go(9.0, 3.0);
    s.Go(9.0, 9.0);
    s.Go(3.0, 9.0);
    s.Go(3.0, 3.0);
    s.Strobe();
  }
  EXPECT_EQ(s.V(0, 0), 2);   // rightwards in row 0
  EXPECT_EQ(s.H(1, 0), 2);   // upwards in column 1
  EXPECT_EQ(s.V(0, 1), -2);  // leftwards in row 1
  EXPECT_EQ(s.H(0, 0), -2);  // downwards in column 0
  EXPECT_EQ(s.NonZeroFaces(), 4);
  EXPECT_EQ(s.tracker.I(), 8.0);  // 4 per loop
  EXPECT_EQ(s.tracker.I_per_period(), (std::vector<double>{4.0, 4.0}));
  EXPECT_EQ(s.tracker.gross_per_period(), (std::vector<double>{4.0, 4.0}));
  // Flow field J = ((F_left + F_right) / 2, (F_bottom + F_top) / 2): a vortex.
  std::vector<double> jx, jz;
  s.tracker.FlowField(jx, jz);
  const int nx = s.tracker.nx();
  EXPECT_EQ(jx[0 * nx + 0], 1.0);
  EXPECT_EQ(jz[0 * nx + 0], -1.0);
  EXPECT_EQ(jx[0 * nx + 1], 1.0);
  EXPECT_EQ(jz[0 * nx + 1], 1.0);
  EXPECT_EQ(jx[1 * nx + 1], -1.0);
  EXPECT_EQ(jz[1 * nx + 1], 1.0);
  EXPECT_EQ(jx[1 * nx + 0], -1.0);
  EXPECT_EQ(jz[1 * nx + 0], -1.0);
  // Back where it started at both strobes: no displacement.
  for (double d : s.tracker.displacement_x()) EXPECT_EQ(d, 0.0);
  for (double d : s.tracker.displacement_z()) EXPECT_EQ(d, 0.0);
  // The reverse loop cancels the flux.
  s.Go(3.0, 9.0);
  s.Go(9.0, 9.0);
  s.Go(9.0, 3.0);
  s.Go(3.0, 3.0);
  s.Strobe();
  EXPECT_EQ(s.V(0, 0), 1);
  EXPECT_EQ(s.tracker.I(), 4.0);
}

TEST(FlowTracker, MultiCellJumpCountsEveryFace) {
  Script s(3.0, 3.0);
  s.Go(27.0, 21.0);  // cell (0,0) -> (4,3) in one step: x first in row 0, then up column 4
  s.Strobe();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(s.V(i, 0), 1) << "face " << i;
  for (int j = 0; j < 3; ++j) EXPECT_EQ(s.H(4, j), 1) << "face " << j;
  EXPECT_EQ(s.NonZeroFaces(), 7);
  EXPECT_EQ(s.tracker.I(), 7.0);
  EXPECT_EQ(s.tracker.gross_per_period()[0], 7.0);
  // The displacement is booked to the cell the grain started from at the last strobe.
  EXPECT_EQ(s.tracker.displacement_x()[0], 24.0);
  EXPECT_EQ(s.tracker.displacement_z()[0], 18.0);
  // Jumping back takes the other staircase (x in row 3, then down column 0).
  s.Go(3.0, 3.0);
  s.Strobe();
  for (int i = 0; i < 4; ++i) EXPECT_EQ(s.V(i, 3), -1) << "face " << i;
  for (int j = 0; j < 3; ++j) EXPECT_EQ(s.H(0, j), -1) << "face " << j;
  EXPECT_EQ(s.tracker.I(), 14.0);
  EXPECT_EQ(s.tracker.displacement_x()[3 * 15 + 4], -24.0);
  // Leaving the grid: positions are clamped to the edge cells, no crossing is counted.
  s.Go(-5.0, 3.0);
  s.Go(3.0, -20.0);
  s.Strobe();
  EXPECT_EQ(s.tracker.gross_per_period()[2], 0.0);
}

// ---- Vessel frame against lab frame ----

// At the strobes (t = n T) z_v = A sin(2 pi n) = 0 to round-off, so the cells
// of the lab frame and the vessel frame coincide; between strobes they differ
// by z_v, and the tracker must use the vessel frame.
TEST(FlowTracker, VesselAndLabFramesAgreeAtTheStrobes) {
  SceneDef s = scenes::Maeno1995(5.0, 3.0, 30.0);
  s.grains.count = 60;
  World world(s);
  PlaceGrainsOnLattice(world, 12);
  world.SetVesselMotion(CaseDrive(world));
  world.SetTime(0.0);
  world.Refresh();
  const long spp = std::lround(DrivePeriod(s) / world.dt());
  const double a = 5.0 * 9.8 / 9.0;
  const ParticleArrays& p = world.particles();
  double worst_zv = 0.0, max_between = 0.0;
  int mismatched = 0;
  for (int period = 1; period <= 5; ++period) {
    for (long k = 0; k < spp; ++k) {
      world.Step();
      if (k == spp / 4) max_between = std::max(max_between, std::abs(world.vessel_z()));
    }
    worst_zv = std::max(worst_zv, std::abs(world.vessel_z()));
    for (std::size_t i = 0; i < p.size(); i += world.per_grain()) {
      if (std::floor(p.z[i] / 6.0) != std::floor((p.z[i] - world.vessel_z()) / 6.0)) ++mismatched;
    }
  }
  // Time is a sum of n dt: its round-off ~1e-12 gives z_v ~ a omega 1e-12.
  EXPECT_LT(worst_zv, 1e-9 * a);
  EXPECT_EQ(mismatched, 0);
  EXPECT_GT(max_between, 0.9 * a);  // a quarter period in, after the ramp, z_v ~ a
}

TEST(FlowTracker, WorldTrackingUsesTheVesselFrame) {
  SceneDef s = scenes::Maeno1995(5.0, 3.0, 30.0);
  s.grains.count = 20;
  World world(s);
  VesselMotion m;
  m.omega = 3.0;
  m.amplitude = 5.0 * 9.8 / 9.0;  // 5.4, most of a cell
  world.SetVesselMotion(m);
  // Grains at fixed vessel-frame positions in the middle of cells.
  std::vector<double> xs, zs;
  for (int g = 0; g < 20; ++g) {
    xs.push_back(3.0 + 6.0 * (g % 14));
    zs.push_back(3.0 + 6.0 * (g / 14) + 6.0);
  }
  auto place = [&](bool rigid_with_vessel) {
    for (int g = 0; g < 20; ++g) {
      world.PlaceGrain(g, xs[g], zs[g] + (rigid_with_vessel ? world.vessel_z() : 0.0), 0.0, 0.0, 0.0);
    }
  };
  for (bool rigid : {true, false}) {
    FlowTracker tracker(s);
    world.SetTime(0.0);
    place(rigid);
    tracker.Begin(world);
    for (int k = 1; k <= 40; ++k) {
      world.SetTime(k * 2 * std::numbers::pi / 3.0 / 8.0);  // eighths of a period
      place(rigid);
      tracker.Track(world);
    }
    tracker.Strobe(world);
    if (rigid) {
      EXPECT_EQ(tracker.gross_per_period()[0], 0.0) << "grains at rest in the vessel cross nothing";
    } else {
      // At rest in the lab, the grains move by -z_v = -+5.4 in the vessel frame:
      // from the cell middle they cross a face every half period.
      EXPECT_GT(tracker.gross_per_period()[0], 20.0 * 5 * 2 - 1);
      EXPECT_EQ(tracker.I(), 0.0);  // back in their cells at t = 5T
    }
  }
}

}  // namespace
}  // namespace vibrobed
