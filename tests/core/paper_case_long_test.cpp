// Full-length paper cases (label "long": run with ctest -L long or
// --gtest_filter='*Long*'). Each takes a few seconds in a Release build.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/scene_checks.hpp"
#include "vibrobed/testing/scene_builders.hpp"

namespace vibrobed {
namespace {

// The most violent case of the grid (Gamma 7, omega 3: a = 7.6) with every
// monitor and the energy budget, the full 40 periods after the initial state.
TEST(PaperCaseLong, HealthyAndBudgetClosedAtGamma7Omega3) {
  SceneDef s = scenes::Maeno1995(7.0, 3.0, 18.0);
  s.measure.energy = true;
  const CaseResult r = RunCase(s);
  ASSERT_EQ(r.status, CaseStatus::kDone) << r.reason;
  const CaseMonitors& m = r.monitors;
  std::printf(
      "G7 w3 Dc18: %.1f s, dz %.2f +- %.2f (initial %.2f), I %.0f (%.1f per period), energy residual %.2e, "
      "max strain %.3f, containment %ld, outside %d, tunnelling max %d mean %.1f, below bottom %d\n",
      r.wall_s, r.delta_z_mean, r.delta_z_sem, r.initial_delta_z, r.I, r.I_per_period, m.energy_residual,
      m.max_spring_strain, m.containment_activations, m.max_grains_outside, m.max_tunnelling, m.mean_tunnelling,
      m.max_below_bottom);
  std::printf("  max overlaps: c-c %.3f c-r %.3f r-r %.3f c-v %.3f r-v %.3f plate %.3f\n", m.max_overlap[0],
              m.max_overlap[1], m.max_overlap[2], m.max_overlap[3], m.max_overlap[4], m.max_overlap[5]);
  // The case fails when a spring strain exceeds the scene's torn_strain (0.9 for
  // maeno1995, a documented deviation from docs/MODEL.md §7.3's 0.5); report it.
  EXPECT_LT(m.max_spring_strain, s.run.torn_strain);
  // With side containment on, centres only poke past the soft backstops and
  // the plate for a moment (1 seen at a strobe); an escaped grain stays out
  // and, with more escaping, would push this up. Recorded, not a failure (docs/MODEL.md §3).
  EXPECT_LE(m.max_grains_outside, 3);
  // Energy budget of the whole case: an O(dt^2) drift of order 1e-3 of the
  // energy turned over (see energy_test); 1e-2 flags a missing power term.
  EXPECT_LT(m.energy_residual, 1e-2);
  EXPECT_EQ(r.delta_z.size(), 40u);
  EXPECT_GT(r.I, 0.0);
  // docs/MODEL.md §7.3: 100-160 of 800 ring discs tunnel at omega = 3; far more means a broken contact law.
  EXPECT_LT(m.max_tunnelling, 400);
}

// Same seed, same bits, for a full case.
TEST(PaperCaseLong, FullCaseIsDeterministic) {
  SceneDef s = scenes::Maeno1995(5.0, 5.0, 24.0);
  s.run.periods = 10;
  const CaseResult a = RunCase(s);
  const CaseResult b = RunCase(s);
  ASSERT_EQ(a.status, CaseStatus::kDone) << a.reason;
  EXPECT_EQ(a.state_hash, b.state_hash);
  EXPECT_EQ(a.delta_z, b.delta_z);
  EXPECT_EQ(a.I, b.I);
}

}  // namespace
}  // namespace vibrobed
