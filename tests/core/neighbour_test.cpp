// Neighbour search: the cell-binned Verlet list against the all-pairs oracle,
// the skin/rebuild criterion with a vibrating vessel and a lab-fixed tube, and
// whole trajectories with either method.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <utility>
#include <vector>

#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/random.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

using PairSet = std::set<std::pair<int, int>>;

PairSet Pairs(const PairList& list, bool symmetric, bool* duplicates) {
  PairSet set;
  for (std::size_t q = 0; q < list.size(); ++q) {
    int a = list.i[q], b = list.j[q];
    if (symmetric && a > b) std::swap(a, b);
    if (!set.insert({a, b}).second) *duplicates = true;
  }
  return set;
}

// A scene with every wall body: vessel discs, the filling extension, the tube.
SceneDef AllBodies(int grains, double dc = 24.0) {
  SceneDef s = scenes::Maeno1995(5.0, 3.0, dc);
  s.grains.count = grains;
  return s;
}

TEST(Neighbours, VerletListMatchesBruteForceOnRandomConfigurations) {
  Random random(2024);
  int compared = 0;
  std::size_t total_mobile = 0, total_wall = 0;
  for (int trial = 0; trial < 60; ++trial) {
    World world(AllBodies(40));
    ParticleArrays& p = world.mutable_particles();
    const int kind = trial % 4;
    for (std::size_t i = 0; i < p.size(); ++i) {
      switch (kind) {
        case 0:  // anywhere in and around the vessel and the extension
          p.x[i] = random.Uniform(-8.0, 98.0);
          p.z[i] = random.Uniform(-8.0, 410.0);
          break;
        case 1:  // a dense cluster near the tube's foot and the bottom
          p.x[i] = random.Uniform(25.0, 45.0);
          p.z[i] = random.Uniform(-2.0, 50.0);
          break;
        case 2:  // dense everywhere in the lower vessel
          p.x[i] = random.Uniform(-2.0, 92.0);
          p.z[i] = random.Uniform(-2.0, 30.0);
          break;
        case 3:  // a few far-flung particles stretch the grid
          p.x[i] = random.Uniform(0.0, 90.0);
          p.z[i] = random.Uniform(0.0, 100.0);
          if (i % 50 == 7) {
            p.x[i] = random.Uniform(-1e5, 1e5);
            p.z[i] = random.Uniform(-1e4, 1e6);
          }
          break;
      }
    }
    // Vessel and extension displaced together (they move with the vessel), the tube not.
    const double zv = random.Uniform(-8.0, 8.0);
    const std::vector<double> offsets = {zv, zv, 0.0};
    std::vector<bool> active = {true, random.Uniform() < 0.5, random.Uniform() < 0.7};
    if (trial % 7 == 3) active = {false, false, false};
    const double skins[] = {0.0, 0.3, 1.0, 2.5};
    const double skin = skins[trial % 4 == kind ? (trial / 4) % 4 : trial % 4];
    NeighbourList cells, brute;
    cells.Build(p, world.walls(), offsets, active, 1.5, skin);
    brute.BuildBruteForce(p, world.walls(), offsets, active, 1.5, skin);
    bool dup_cells = false, dup_brute = false;
    const PairSet mc = Pairs(cells.mobile(), true, &dup_cells), mb = Pairs(brute.mobile(), true, &dup_brute);
    const PairSet wc = Pairs(cells.wall(), false, &dup_cells), wb = Pairs(brute.wall(), false, &dup_brute);
    EXPECT_FALSE(dup_cells) << "trial " << trial;
    EXPECT_FALSE(dup_brute) << "trial " << trial;
    EXPECT_EQ(mc, mb) << "mobile pairs, trial " << trial << " kind " << kind << " skin " << skin;
    EXPECT_EQ(wc, wb) << "wall pairs, trial " << trial << " kind " << kind << " skin " << skin;
    // No pair inside one grain.
    for (const auto& [a, b] : mc) EXPECT_NE(p.grain[a], p.grain[b]);
    // The second wall list (the World keeps the lab-fixed tube there) takes only
    // its selected bodies and leaves the mobile list alone.
    const std::vector<bool> tube_only = {false, false, active[kTubeBody]};
    NeighbourList tube_brute;
    tube_brute.BuildBruteForce(p, world.walls(), offsets, tube_only, 1.5, skin);
    cells.BuildSecondWalls(p, world.walls(), offsets, tube_only, 1.5, skin);
    bool dup_second = false;
    EXPECT_EQ(Pairs(cells.second_wall(), false, &dup_second), Pairs(tube_brute.wall(), false, &dup_second))
        << "second wall list, trial " << trial;
    EXPECT_FALSE(dup_second);
    EXPECT_EQ(Pairs(cells.mobile(), true, &dup_second), mb) << "trial " << trial;
    total_mobile += mb.size();
    total_wall += wb.size();
    ++compared;
  }
  std::printf("compared %d configurations: %zu mobile and %zu wall pairs in all\n", compared, total_mobile, total_wall);
  // The configurations must be dense enough to test something.
  EXPECT_GT(total_mobile, 5000u);
  EXPECT_GT(total_wall, 2000u);
}

// The oracle itself: every pair closer than r_i + r_j + skin, none farther.
TEST(Neighbours, BruteForceListsExactlyThePairsWithinTheCutoff) {
  World world(AllBodies(10));
  Random random(3);
  ParticleArrays& p = world.mutable_particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] = random.Uniform(20.0, 40.0);
    p.z[i] = random.Uniform(40.0, 60.0);
  }
  const double skin = 0.7;
  const std::vector<double> offsets = {1.0, 1.0, 0.0};
  NeighbourList brute;
  brute.BuildBruteForce(p, world.walls(), offsets, {true, false, true}, 1.5, skin);
  bool dup = false;
  const PairSet mobile = Pairs(brute.mobile(), true, &dup);
  const PairSet wall = Pairs(brute.wall(), false, &dup);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = std::hypot(p.x[j] - p.x[i], p.z[j] - p.z[i]);
      const bool listed = mobile.count({static_cast<int>(i), static_cast<int>(j)}) > 0;
      const bool expected = p.grain[i] != p.grain[j] && d < p.radius[i] + p.radius[j] + skin;
      EXPECT_EQ(listed, expected) << i << " " << j;
    }
    for (std::size_t w = 0; w < world.walls().size(); ++w) {
      const int body = world.walls().body[w];
      const double d = std::hypot(world.walls().x[w] - p.x[i], world.walls().z[w] + offsets[body] - p.z[i]);
      const bool listed = wall.count({static_cast<int>(i), static_cast<int>(w)}) > 0;
      const bool expected = body != kExtensionBody && d < p.radius[i] + 1.5 + skin;
      EXPECT_EQ(listed, expected) << i << " wall " << w;
    }
  }
  EXPECT_GT(mobile.size(), 20u);
  EXPECT_GT(wall.size(), 5u);  // the tube column at x = 33 passes through the box
}

// A small, violently moving bed: grains on the fill lattice with large random
// velocities in a vessel vibrating from t = 0 without ramp (Gamma 5, omega 3),
// tube in place.
void ShakenBed(World& world, std::uint64_t seed, double speed) {
  PlaceGrainsOnLattice(world, seed);
  Random random(seed + 1);
  ParticleArrays& p = world.mutable_particles();
  for (int g = 0; g < world.grain_count(); ++g) {
    const double vx = random.Uniform(-speed, speed), vz = random.Uniform(-speed, speed);
    for (int s = 0; s < world.per_grain(); ++s) {
      p.vx[g * world.per_grain() + s] += vx;
      p.vz[g * world.per_grain() + s] += vz;
    }
  }
  VesselMotion m;
  m.omega = world.scene().drive.omega;
  m.amplitude = world.scene().drive.gamma * 9.8 / (m.omega * m.omega);
  world.SetVesselMotion(m);
  world.SetTime(0.0);
  world.Refresh();
}

SceneDef ShakenScene(NeighbourMethod method) {
  SceneDef s = AllBodies(30, 30.0);
  s.tube.hs = 12.0;  // tube foot among the grains, so they hit it from the first period
  s.neighbour.method = method;
  s.measure.monitors = false;
  return s;
}

// Every overlapping pair must be in the current lists (the vessel's walls in
// wall(), the lab-fixed tube in second_wall()). Counts the overlapping pairs
// (all, with the tube) and flags a missed one.
struct ContactCount {
  long all = 0, tube = 0;
  bool missed = false;
};
ContactCount CheckListsCoverContacts(const World& world) {
  ContactCount c;
  const ParticleArrays& p = world.particles();
  bool dup = false;
  const PairSet mobile = Pairs(world.neighbours().mobile(), true, &dup);
  PairSet wall = Pairs(world.neighbours().wall(), false, &dup);
  for (const auto& pair : Pairs(world.neighbours().second_wall(), false, &dup)) wall.insert(pair);
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.grain[i] == p.grain[j]) continue;
      const double dx = p.x[j] - p.x[i], dz = p.z[j] - p.z[i], r = p.radius[i] + p.radius[j];
      if (dx * dx + dz * dz < r * r) {
        ++c.all;
        if (!mobile.count({static_cast<int>(i), static_cast<int>(j)})) c.missed = true;
      }
    }
    for (std::size_t w = 0; w < world.walls().size(); ++w) {
      const Body body = static_cast<Body>(world.walls().body[w]);
      if (!world.body_active(body)) continue;
      const double dx = world.walls().x[w] - p.x[i];
      const double dz = world.walls().z[w] + world.BodyOffset(body) - p.z[i], r = p.radius[i] + 1.5;
      if (dx * dx + dz * dz < r * r) {
        ++c.all;
        if (body == kTubeBody) ++c.tube;
        if (!wall.count({static_cast<int>(i), static_cast<int>(w)})) c.missed = true;
      }
    }
  }
  return c;
}

// The half-skin displacement criterion in the vessel frame (mobile pairs and
// vessel discs) and in the lab frame (the tube) never misses a contact: a
// violently moving bed.
TEST(Neighbours, RebuildCriterionNeverMissesAContact) {
  World world(ShakenScene(NeighbourMethod::kVerletList));
  ShakenBed(world, 9, 6.0);
  long contacts = 0, tube_contacts = 0;
  const long builds0 = world.neighbours().builds();
  for (int n = 0; n < 2000; ++n) {
    world.Step();
    const ContactCount c = CheckListsCoverContacts(world);
    ASSERT_FALSE(c.missed) << "step " << n;
    contacts += c.all;
    tube_contacts += c.tube;
  }
  const long builds = world.neighbours().builds() - builds0;
  std::printf("shaken bed, 2000 steps: %ld contacts all listed (%ld with the tube), %ld rebuilds\n", contacts,
              tube_contacts, builds);
  EXPECT_GT(tube_contacts, 100);
  EXPECT_GT(builds, 20);    // the lists were rebuilt many times ...
  EXPECT_LT(builds, 1500);  // ... but not every step
}

// Grains at rest in the vessel frame (discs on the bottom row, Gamma 0.8 at
// omega = 1, so a = 7.8 and nothing lifts off) while the lab-fixed tube sweeps
// down onto them: only the lab-frame criterion can trigger the rebuilds.
TEST(Neighbours, RebuildCriterionSeesTheStaticTube) {
  SceneDef s = scenes::Maeno1995(0.8, 1.0, 30.0);
  s.grains.count = 6;
  s.grains.shape = GrainShape::kDisc;
  s.tube.hs = 16.0;  // its foot reaches 16 - 7.8 - 4.24 = 3.9 above a grain's centre: overlap 0.3
  s.measure = MeasureDef{};
  World world(s);
  const double xs[] = {22.5, 28.5, 34.5, 55.5, 61.5, 67.5};  // in the bottom row's hollows
  for (int g = 0; g < 6; ++g) world.PlaceGrain(g, xs[g], std::sqrt(18.0), 0, 0, 0);
  VesselMotion m;
  m.omega = 1.0;
  m.amplitude = 0.8 * 9.8;
  world.SetVesselMotion(m);
  const double period = 2 * std::numbers::pi;
  world.SetTime(0.75 * period);  // start at the lowest point, at rest
  for (int g = 0; g < 6; ++g) world.PlaceGrain(g, xs[g], std::sqrt(18.0) - m.amplitude, 0, 0, 0);
  world.Refresh();
  long tube_contacts = 0;
  const long steps = std::lround(period / world.dt());
  for (long n = 0; n < steps; ++n) {
    world.Step();
    const ContactCount c = CheckListsCoverContacts(world);
    ASSERT_FALSE(c.missed) << "step " << n;
    tube_contacts += c.tube;
  }
  std::printf("resting bed under the tube: %ld tube contacts all listed, %ld full builds, %ld tube-list builds\n",
              tube_contacts, world.neighbours().builds(), world.neighbours().second_builds());
  EXPECT_GT(tube_contacts, 100);
  EXPECT_GT(world.neighbours().builds() + world.neighbours().second_builds(), 10);
}

// The same run with the oracle: trajectories agree to round-off (the force sums
// are accumulated in a different order, so not bitwise).
TEST(Neighbours, BruteForceRunGivesTheSameTrajectory) {
  World lists(ShakenScene(NeighbourMethod::kVerletList));
  World brute(ShakenScene(NeighbourMethod::kBruteForce));
  ShakenBed(lists, 9, 6.0);
  ShakenBed(brute, 9, 6.0);
  double worst = 0.0;
  for (int n = 0; n < 1500; ++n) {
    lists.Step();
    brute.Step();
    const ParticleArrays& a = lists.particles();
    const ParticleArrays& b = brute.particles();
    for (std::size_t i = 0; i < a.size(); ++i)
      worst = std::max({worst, std::abs(a.x[i] - b.x[i]), std::abs(a.z[i] - b.z[i])});
  }
  std::printf("Verlet lists vs brute force after 1500 steps: max position difference %.2e\n", worst);
  // Round-off of ~1e-16 per force sum, amplified by the collisions of a
  // chaotic bed over 1.5 time units; a missed or spurious pair would give >= 1e-3.
  EXPECT_LT(worst, 1e-8);
}

}  // namespace
}  // namespace vibrobed
