// Every lane path this machine runs gives the same bits (include/vibrobed/core/lanes.hpp):
// the small paper case, with grain counts that leave every remainder modulo
// the lane widths, both integrators, with and without the energy sums and monitors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "vibrobed/core/case_runner.hpp"
#include "vibrobed/core/lanes.hpp"
#include "core_test_util.hpp"
#include "vibrobed/core/state_hash.hpp"

namespace vibrobed {
namespace {

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Restores the path the process had when the test started.
struct LanePathGuard {
  LanePath saved = ActiveLanePath();
  ~LanePathGuard() { SetLanePath(saved); }
};

TEST(LanePaths, TwoLanesAlwaysAvailableAndPreferredIsTheDefault) {
  const std::vector<LanePath> paths = AvailableLanePaths();
  ASSERT_FALSE(paths.empty());
  EXPECT_EQ(paths.front(), LanePath::kLanes2);
  std::printf("available:");
  for (LanePath p : paths) std::printf(" %s", LanePathName(p).c_str());
  std::printf("\n");
  const bool avx2 = std::find(paths.begin(), paths.end(), LanePath::kLanes4) != paths.end();
  EXPECT_EQ(PreferredLanePath(), avx2 ? LanePath::kLanes4 : LanePath::kLanes2);
  if (std::getenv("VIBROBED_LANES") == nullptr) {
    EXPECT_EQ(ActiveLanePath(), PreferredLanePath());
  }
}

TEST(LanePaths, UnavailablePathIsRefused) {
  const std::vector<LanePath> paths = AvailableLanePaths();
  for (LanePath p : {LanePath::kLanes4, LanePath::kLanes8}) {
    if (std::find(paths.begin(), paths.end(), p) != paths.end()) continue;
    EXPECT_THROW(SetLanePath(p), std::invalid_argument);
  }
}

TEST(LanePaths, EveryPathGivesTheSameBits) {
  const std::vector<LanePath> paths = AvailableLanePaths();
  if (paths.size() < 2) GTEST_SKIP() << "only one lane path on this machine";
  LanePathGuard guard;
  int compared = 0;
  for (Integrator integrator : {Integrator::kVerlet, Integrator::kGear}) {
    for (int grains : {29, 30, 31, 33}) {
      for (bool sums : {false, true}) {
        SceneDef s = testing::SmallPaperCase(17, integrator);
        s.grains.count = grains;
        s.measure.energy = sums;
        s.measure.monitors = sums;
        SetLanePath(paths.front());
        const CaseResult ref = RunCase(s);
        ASSERT_EQ(ref.status, CaseStatus::kDone) << ref.reason;
        for (std::size_t k = 1; k < paths.size(); ++k) {
          SetLanePath(paths[k]);
          const CaseResult r = RunCase(s);
          SCOPED_TRACE(LanePathName(paths[k]) + ", " + std::to_string(grains) + " grains, sums " +
                       std::to_string(sums) + ", gear " + std::to_string(integrator == Integrator::kGear));
          ASSERT_EQ(r.status, CaseStatus::kDone) << r.reason;
          EXPECT_EQ(HashToHex(r.state_hash), HashToHex(ref.state_hash));
          EXPECT_EQ(r.steps, ref.steps);
          EXPECT_EQ(r.settle_steps, ref.settle_steps);
          EXPECT_TRUE(SameBits(r.delta_z, ref.delta_z));
          EXPECT_TRUE(SameBits(r.z_outside, ref.z_outside));
          EXPECT_TRUE(SameBits(r.final_kinetic_energy, ref.final_kinetic_energy));
          EXPECT_TRUE(SameBits(r.monitors.energy_residual, ref.monitors.energy_residual));
          EXPECT_TRUE(SameBits(r.monitors.max_spring_strain, ref.monitors.max_spring_strain));
          for (std::size_t c = 0; c < r.monitors.max_overlap.size(); ++c) {
            EXPECT_TRUE(SameBits(r.monitors.max_overlap[c], ref.monitors.max_overlap[c])) << "class " << c;
          }
          ++compared;
        }
      }
    }
  }
  EXPECT_EQ(compared, 16 * static_cast<int>(paths.size() - 1));
}

}  // namespace
}  // namespace vibrobed
