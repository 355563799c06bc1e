// The committed golden state hash: the exact bits of one small scene after a
// few periods, for both integrators. The bitwise-determinism claims (same
// bits for any rank count, any lane width, -march=native or not) rest on the
// core's arithmetic being exactly what the source says (-ffp-contract=off,
// no fast-math, fixed summation order); a compiler, flag or refactoring change
// that alters a single bit fails here. If a change is meant to alter the
// physics, update the hashes in the same commit and say why.
#include <gtest/gtest.h>

#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/scene_builders.hpp"
#include "vibrobed/core/state_hash.hpp"

namespace vibrobed {
namespace {

// The paper's case shrunk to 30 grains, 3 time units of settling, 2 periods;
// energy and monitors on, so every force kernel variant runs.
SceneDef Small(Integrator integrator) {
  SceneDef s = scenes::Maeno1995(6.0, 4.0, 24.0);
  s.grains.count = 30;
  s.init.drag_time = 2.0;
  s.init.free_settle_time = 1.0;
  s.run.periods = 2;
  s.run.transient_periods = 1;
  s.run.seed = 17;
  s.run.integrator = integrator;
  s.measure.energy = true;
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
