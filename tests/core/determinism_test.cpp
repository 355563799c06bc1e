// Determinism: a case is a pure function of its SceneDef and seed, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "core_test_util.hpp"
#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/initial_state.hpp"
#include "vibrobed/core/state_hash.hpp"
#include "vibrobed/core/world.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

SceneDef Quick(std::uint64_t seed, Integrator integrator = Integrator::kVerlet) {
  return testing::SmallPaperCase(seed, integrator);
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void ExpectIdentical(const CaseResult& a, const CaseResult& b) {
  EXPECT_EQ(a.state_hash, b.state_hash);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.settle_steps, b.settle_steps);
  EXPECT_TRUE(SameBits(a.delta_z, b.delta_z));
  EXPECT_TRUE(SameBits(a.z_outside, b.z_outside));
  EXPECT_TRUE(SameBits(a.flow_jx, b.flow_jx));
  EXPECT_TRUE(SameBits(a.I_period, b.I_period));
  EXPECT_EQ(std::memcmp(&a.final_kinetic_energy, &b.final_kinetic_energy, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&a.monitors.energy_residual, &b.monitors.energy_residual, sizeof(double)), 0);
}

TEST(Determinism, SameSeedSameBitsDifferentSeedDifferentState) {
  for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
    const CaseResult a = RunCase(Quick(17, integrator));
    const CaseResult b = RunCase(Quick(18, integrator));
    const CaseResult c = RunCase(Quick(17, integrator));  // after another case in the same process
    ASSERT_EQ(a.status, CaseStatus::kDone) << a.reason;
    ASSERT_EQ(b.status, CaseStatus::kDone) << b.reason;
    ASSERT_EQ(c.status, CaseStatus::kDone) << c.reason;
    std::printf("seed 17: %s, seed 18: %s, seed 17 again: %s (%ld steps)\n", HashToHex(a.state_hash).c_str(),
                HashToHex(b.state_hash).c_str(), HashToHex(c.state_hash).c_str(), a.steps);
    EXPECT_GT(a.steps, 0);
    ExpectIdentical(a, c);
    EXPECT_NE(a.state_hash, b.state_hash);
    EXPECT_FALSE(SameBits(a.z_outside, b.z_outside));
  }
}

// The hash sees every bit of the state: one ulp in one coordinate changes it.
TEST(Determinism, StateHashSeesOneUlp) {
  SceneDef s = Quick(3);
  World world(s);
  PlaceGrainsOnLattice(world, 3);
  world.Refresh();
  const std::uint64_t h0 = StateHash(world);
  EXPECT_EQ(h0, StateHash(world));
  ParticleArrays& p = world.mutable_particles();
  for (auto* a : {&p.x, &p.z, &p.vx, &p.vz}) {
    double& v = (*a)[77];
    const double keep = v;
    v = std::nextafter(v, 1e300);
    EXPECT_NE(StateHash(world), h0);
    v = keep;
  }
  EXPECT_EQ(StateHash(world), h0);
  world.SetTime(std::nextafter(world.time(), 1.0));
  EXPECT_NE(StateHash(world), h0);
  EXPECT_EQ(HashToHex(0x0123456789abcdefULL), "0123456789abcdef");
}

// Two worlds stepped side by side stay bitwise equal at every check point.
TEST(Determinism, TwoWorldsStepInLockstep) {
  const SceneDef s = Quick(5);
  World a(s), b(s);
  for (World* w : {&a, &b}) {
    PlaceGrainsOnLattice(*w, 5);
    w->SetVesselMotion(CaseDrive(*w));
    w->SetTime(0.0);
    w->Refresh();
  }
  for (int k = 0; k < 10; ++k) {
    a.Steps(300);
    b.Steps(300);
    ASSERT_EQ(StateHash(a), StateHash(b)) << "after " << a.step_count() << " steps";
  }
  EXPECT_NE(a.vessel_z(), 0.0);
}

}  // namespace
}  // namespace vibrobed
