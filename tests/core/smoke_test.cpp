#include <gtest/gtest.h>

#include <cstdio>

#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

TEST(Smoke, PaperCaseShortRunFinishes) {
  SceneDef s = scenes::Maeno1995();
  s.run.periods = 2;
  s.run.transient_periods = 1;
  const CaseResult r = RunCase(s);
  EXPECT_EQ(r.status, CaseStatus::kDone) << r.reason;
  EXPECT_EQ(r.delta_z.size(), 2u);
  std::printf("wall %.2f s settle %ld steps %ld dz %g I %g sps %.3g builds %ld\n", r.wall_s, r.settle_steps, r.steps,
              r.initial_delta_z, r.I, r.sub_particle_steps_per_s, r.monitors.neighbour_builds);
  for (int k = 0; k < 8; ++k) std::printf("%s %.3f\n", kPhaseNames[k].data(), r.profile.seconds[k]);
}

}  // namespace
}  // namespace vibrobed
