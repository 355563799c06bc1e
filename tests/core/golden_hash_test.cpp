// The committed golden state hash: the exact bits of one small scene after a
// few periods, for both integrators. The bitwise-determinism claims (same
// bits for any rank count, any lane width, -march=native or not) rest on the
// core's arithmetic being exactly what the source says (-ffp-contract=off,
// no fast-math, fixed summation order); a compiler, flag or refactoring change
// that alters a single bit fails here. If a change is meant to alter the
// physics, update the hashes in the same commit and say why.
#include <gtest/gtest.h>

#include "core_test_util.hpp"
#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/state_hash.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

// The paper's case shrunk (testing::SmallPaperCase, seed 17) with monitors on
// too, so every force kernel variant runs.
SceneDef Small(Integrator integrator) {
  SceneDef s = testing::SmallPaperCase(17, integrator);
  s.measure.monitors = true;
  return s;
}

TEST(GoldenStateHash, SmallPaperSceneVerlet) {
  const CaseResult r = RunCase(Small(Integrator::kVerlet));
  ASSERT_EQ(r.status, CaseStatus::kDone) << r.reason;
  EXPECT_EQ(HashToHex(r.state_hash), "0c6b1b828fdf69ae");
}

TEST(GoldenStateHash, SmallPaperSceneGear) {
  const CaseResult r = RunCase(Small(Integrator::kGear));
  ASSERT_EQ(r.status, CaseStatus::kDone) << r.reason;
  EXPECT_EQ(HashToHex(r.state_hash), "e0b8572731ced56a");
}

}  // namespace
}  // namespace vibrobed
