// InputError messages: "FILE:LINE: key 'section.key': reason", one line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "scene_test_util.hpp"
#include "vibrobed/core/scene_checks.hpp"

namespace vibrobed::scene::testing {
namespace {

std::string G6(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

TEST(InputErrorFormat, FileLineKeyReason) {
  const InputError e("a.toml", 7, "drive.omega", "must be > 0, got -1");
  EXPECT_STREQ(e.what(), "a.toml:7: key 'drive.omega': must be > 0, got -1");
  EXPECT_EQ(e.file(), "a.toml");
  EXPECT_EQ(e.line(), 7);
  EXPECT_EQ(e.key(), "drive.omega");
}

TEST(InputErrorFormat, LineZeroAndNoKeyAreLeftOut) {
  EXPECT_STREQ(InputError("a.toml", 0, "run.dt", "too big (from --set)").what(),
               "a.toml: key 'run.dt': too big (from --set)");
  EXPECT_STREQ(InputError("a.toml", 3, "", "TOML syntax error: x").what(), "a.toml:3: TOML syntax error: x");
}

TEST(InputErrorFormat, AlwaysOneLine) {
  const InputError e("a.toml", 1, "k.k", "first\nsecond\r\n");
  EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
}

TEST(SceneErrors, UnknownKeySuggestsNearest) {
  const InputError e = CatchInputError([] { BuildText("[drive]\ngamma = 5.0\nomgea = 3.0\n", "typo.toml"); });
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "drive.omgea");
  EXPECT_STREQ(e.what(), "typo.toml:3: key 'drive.omgea': unknown key, did you mean 'drive.omega'?");
}

TEST(SceneErrors, KeyInTheWrongSectionSuggestsItsSection) {
  const InputError e = CatchInputError([] { BuildText("[run]\nomega = 3.0\n"); });
  EXPECT_TRUE(Contains(e.what(), "did you mean 'drive.omega'?")) << e.what();
}

TEST(SceneErrors, UnknownKeyWithoutNeighbourListsTheSection) {
  const InputError e = CatchInputError([] { BuildText("[drive]\nfrequency_hz = 3.0\n"); });
  EXPECT_TRUE(Contains(e.what(), "gamma, omega, ramp_periods")) << e.what();
}

TEST(SceneErrors, UnknownSectionSuggestsNearest) {
  const InputError e = CatchInputError([] { BuildText("[grain]\ncount = 5\n"); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_TRUE(Contains(e.what(), "did you mean [grains]?")) << e.what();
}

TEST(SceneErrors, DtAboveTheLimitShowsBothNumbers) {
  const std::string text = "[run]\ndt = 0.05\n";
  SceneDef def;
  def.run.dt = 0.05;
  const InputError e = CatchInputError([&] { BuildText(text, "dt.toml"); });
  EXPECT_EQ(e.key(), "run.dt");
  EXPECT_EQ(e.line(), 2);
  EXPECT_TRUE(Contains(e.what(), G6(ActualDt(def)))) << e.what();
  EXPECT_TRUE(Contains(e.what(), G6(StableDtLimit(def)))) << e.what();
}

TEST(SceneErrors, DtJustBelowTheLimitIsAccepted) {
  SceneDef def;
  def.run.dt = 0.9 * StableDtLimit(def);
  ASSERT_LE(ActualDt(def), StableDtLimit(def));
  EXPECT_NO_THROW(BuildText("[run]\ndt = " + G6(def.run.dt) + "\n"));
}

TEST(SceneErrors, SettlingStepAboveTheLimitNamesItsFactor) {
  SceneDef def;
  const double factor = std::ceil(1.01 * StableDtLimit(def) / ActualDt(def));
  const InputError e =
      CatchInputError([&] { BuildText("[init]\ndrag = 2.0\nsettle_dt_factor = " + G6(factor) + "\n", "s.toml"); });
  EXPECT_EQ(e.key(), "init.settle_dt_factor");
  EXPECT_EQ(e.line(), 3);
  EXPECT_TRUE(Contains(e.what(), "settling step too large")) << e.what();
  EXPECT_TRUE(Contains(e.what(), G6(StableDtLimit(def)))) << e.what();
  EXPECT_NO_THROW(BuildText("[init]\nsettle_dt_factor = " + G6(factor - 1.0) + "\n"));
}

TEST(SceneErrors, MaxDtFractionTightensTheLimit) {
  const InputError e = CatchInputError([] { BuildText("[run]\nmax_dt_fraction = 0.05\n"); });
  EXPECT_EQ(e.key(), "run.dt");
  EXPECT_EQ(e.line(), 0);
  EXPECT_TRUE(Contains(e.what(), "(default value)")) << e.what();
}

TEST(SceneErrors, MaxDtFractionMessageNamesFractionLimitAndAllowed) {
  SceneDef def;
  def.run.max_dt_fraction = 0.05;
  const InputError e = CatchInputError([] { BuildText("[run]\nmax_dt_fraction = 0.05\n"); });
  EXPECT_TRUE(Contains(e.what(), "run.max_dt_fraction 0.05 x the Verlet stability limit 2/omega_max")) << e.what();
  EXPECT_TRUE(Contains(e.what(), G6(StableDtLimit(def)))) << e.what();
  EXPECT_TRUE(Contains(e.what(), G6(0.05 * StableDtLimit(def)))) << e.what();
  EXPECT_TRUE(Contains(e.what(), G6(ActualDt(def)))) << e.what();
}

// The 5-value Gear corrector is stable only up to omega dt = 1.1 (Verlet: 2):
// dt = 0.012 is fine for Verlet but blows up the paper case with Gear
// (docs/ACCURACY.md), so the guard refuses it and names the Gear limit.
TEST(SceneErrors, GearHasItsOwnLowerLimit) {
  SceneDef def;
  def.run.integrator = Integrator::kGear;
  def.run.dt = 0.012;
  ASSERT_LT(StableDtLimit(def), 0.6 * 2.0 / MaxAngularFrequency(def));
  const InputError e = CatchInputError([] { BuildText("[run]\nintegrator = \"gear\"\ndt = 0.012\n", "gear.toml"); });
  EXPECT_EQ(e.key(), "run.dt");
  EXPECT_EQ(e.line(), 3);
  EXPECT_TRUE(Contains(e.what(), "exceeds the Gear stability limit 1.1/omega_max = " + G6(StableDtLimit(def))))
      << e.what();
  EXPECT_NO_THROW(BuildText("[run]\nintegrator = \"verlet\"\ndt = 0.012\n"));
  EXPECT_NO_THROW(BuildText("[run]\nintegrator = \"gear\"\ndt = " + G6(0.9 * StableDtLimit(def)) + "\n"));
}

TEST(SceneErrors, DefaultValueIsBlamedWithLineZero) {
  // 1000 grains bury the default tube (top at 150).
  const InputError e = CatchInputError([] { BuildText("[grains]\ncount = 1000\n[tube]\ndc = 30\n"); });
  EXPECT_EQ(e.key(), "tube.hc");
  EXPECT_EQ(e.line(), 0);
  EXPECT_TRUE(Contains(e.what(), "tube top below the bed")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "(default value)")) << e.what();
}

TEST(SceneErrors, SyntaxErrorNamesFileAndLine) {
  const InputError e = CatchInputError([] { BuildText("[drive]\ngamma = 5.0\nomega = \"3\n", "syntax.toml"); });
  EXPECT_EQ(e.file(), "syntax.toml");
  EXPECT_EQ(e.line(), 3);
  EXPECT_TRUE(Contains(e.what(), "syntax.toml:3: TOML syntax error")) << e.what();
}

TEST(SceneErrors, MissingFileSaysCannotOpen) {
  const std::filesystem::path missing = SourceDir() / "campaigns" / "scenes" / "no_such_scene.toml";
  const InputError e = CatchInputError([&] { LoadScene(missing, {}); });
  EXPECT_TRUE(Contains(e.what(), missing.string())) << e.what();
  EXPECT_TRUE(Contains(e.what(), "cannot open")) << e.what();
}

TEST(SceneErrors, TopLevelKeyIsRejected) {
  const InputError e = CatchInputError([] { BuildText("count = 200\n"); });
  EXPECT_TRUE(Contains(e.what(), "did you mean 'grains.count'?")) << e.what();
}

TEST(SceneErrors, NonFiniteNumbersAreRejected) {
  const InputError e = CatchInputError([] { BuildText("[drive]\ngamma = inf\n"); });
  EXPECT_TRUE(Contains(e.what(), "finite")) << e.what();
}

}  // namespace
}  // namespace vibrobed::scene::testing
