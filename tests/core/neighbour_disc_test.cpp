// Neighbour lists of disc scenes (equal discs, one per grain, flat walls): the
// cell search's fast path for equal discs against the all-pairs oracle, the
// displacement criterion (two largest displacements about a common shift) in
// a violently shaken disc bed, and bitwise determinism of the disc kernels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>
#include <vector>

#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/random.hpp"
#include "vibrobed/core/state_hash.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

using PairSet = std::set<std::pair<int, int>>;

PairSet Symmetric(const PairList& list, bool* duplicates) {
  PairSet set;
  for (std::size_t q = 0; q < list.size(); ++q) {
    const int a = std::min(list.i[q], list.j[q]), b = std::max(list.i[q], list.j[q]);
    if (!set.insert({a, b}).second) *duplicates = true;
  }
  return set;
}

TEST(DiscNeighbours, EqualDiscListMatchesBruteForce) {
  Random random(77);
  std::size_t total = 0;
  for (int trial = 0; trial < 40; ++trial) {
    World world(scenes::Discs(300));
    ParticleArrays& p = world.mutable_particles();
    const double width = world.scene().vessel.width;  // 54
    for (std::size_t i = 0; i < p.size(); ++i) {
      switch (trial % 4) {
        case 0:  // dense, overlapping
          p.x[i] = random.Uniform(0.0, width);
          p.z[i] = random.Uniform(0.0, 40.0);
          break;
        case 1:  // a wide, shallow bed (the long axis is x)
          p.x[i] = random.Uniform(-10.0, 10 * width);
          p.z[i] = random.Uniform(0.0, 12.0);
          break;
        case 2:  // a tall column (the long axis is z)
          p.x[i] = random.Uniform(0.0, 12.0);
          p.z[i] = random.Uniform(-5.0, 600.0);
          break;
        case 3:  // far-flung discs stretch the grid
          p.x[i] = random.Uniform(0.0, width);
          p.z[i] = random.Uniform(0.0, 60.0);
          if (i % 37 == 5) {
            p.x[i] = random.Uniform(-1e5, 1e5);
            p.z[i] = random.Uniform(-1e4, 1e6);
          }
          break;
      }
    }
    const double skins[] = {0.0, 0.4, 1.0, 3.0};
    const double skin = skins[(trial / 4) % 4];
    NeighbourList cells, brute;
    const std::vector<double> offsets = {0.0, 0.0, 0.0};
    const std::vector<bool> none = {false, false, false};
    cells.Build(p, world.walls(), offsets, none, 1.5, skin);
    brute.BuildBruteForce(p, world.walls(), offsets, none, 1.5, skin);
    bool dup_cells = false, dup_brute = false;
    const PairSet a = Symmetric(cells.mobile(), &dup_cells), b = Symmetric(brute.mobile(), &dup_brute);
    EXPECT_FALSE(dup_cells) << "trial " << trial;
    EXPECT_EQ(a, b) << "trial " << trial << " skin " << skin;
    // Every pair is of the one class (centre-centre).
    EXPECT_EQ(cells.mobile().ClassEnd(0), cells.mobile().size());
    total += b.size();
  }
  std::printf("equal discs: %zu pairs compared\n", total);
  EXPECT_GT(total, 20000u);
}

// Every overlapping pair is listed at every step of a shaken disc bed: discs
// on the scene's lattice with large random velocities, the vessel vibrating
// from t = 0 (the scene has no ramp).
void CheckShakenDiscs(double skin) {
  SceneDef s = scenes::Discs(400);
  s.neighbour.skin = skin;
  World world(s);
  PlaceGrainsOnLattice(world, 4);
  Random random(5);
  ParticleArrays& p = world.mutable_particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] += random.Uniform(-30.0, 30.0);
    p.vz[i] += random.Uniform(-30.0, 30.0);
  }
  world.SetVesselMotion(CaseDrive(world));
  world.SetTime(0.0);
  world.Refresh();
  long contacts = 0;
  const long builds0 = world.neighbours().builds();
  for (int n = 0; n < 1500; ++n) {
    world.Step();
    bool dup = false;
    const PairSet listed = Symmetric(world.neighbours().mobile(), &dup);
    ASSERT_FALSE(dup);
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double dx = p.x[j] - p.x[i], dz = p.z[j] - p.z[i], r = p.radius[i] + p.radius[j];
        if (dx * dx + dz * dz < r * r) {
          ++contacts;
          ASSERT_TRUE(listed.count({static_cast<int>(i), static_cast<int>(j)})) << "step " << n << " skin " << skin;
        }
      }
    }
  }
  const long builds = world.neighbours().builds() - builds0;
  std::printf("shaken discs, skin %.1f: %ld contacts in 1500 steps all listed, %ld rebuilds\n", skin, contacts, builds);
  EXPECT_GT(contacts, 50000);
  EXPECT_GT(builds, 10);
  EXPECT_LT(builds, 1500);
}

TEST(DiscNeighbours, CriterionNeverMissesAContactSkin1) { CheckShakenDiscs(1.0); }
TEST(DiscNeighbours, CriterionNeverMissesAContactSkin3) { CheckShakenDiscs(3.0); }

// Two disc worlds stepped side by side stay bitwise equal.
TEST(DiscNeighbours, DiscWorldsStepInLockstep) {
  const SceneDef s = scenes::Discs(1000);
  World a(s), b(s);
  for (World* w : {&a, &b}) PrepareInitialState(*w, s.run.seed);
  for (int k = 0; k < 6; ++k) {
    a.Steps(500);
    b.Steps(500);
    ASSERT_EQ(StateHash(a), StateHash(b)) << "after " << a.step_count() << " steps";
  }
  EXPECT_GT(a.neighbours().builds(), 100);
}

}  // namespace
}  // namespace vibrobed
