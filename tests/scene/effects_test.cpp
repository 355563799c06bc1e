// [scene] effects and measurements map onto the enabled flags and MeasureDef bools.
#include <gtest/gtest.h>

#include <string>

#include "scene_test_util.hpp"

namespace vibrobed::scene::testing {
namespace {

struct EffectFlags {
  bool vibration, bottom_plate, side_containment, gravity, internal_damping;
};

EffectFlags Flags(const SceneDef& d) {
  return {d.drive.enabled, d.plate.enabled, d.containment.enabled, d.gravity.enabled, d.internal_damping};
}

TEST(SceneEffects, AbsentListKeepsStructDefaults) {
  const EffectFlags f = Flags(BuildText("[scene]\nname = \"x\"\n"));
  EXPECT_TRUE(f.vibration && f.bottom_plate && f.side_containment && f.gravity && f.internal_damping);
}

TEST(SceneEffects, EmptyListTurnsEverythingOff) {
  const EffectFlags f = Flags(BuildText("[scene]\neffects = []\n"));
  EXPECT_FALSE(f.vibration || f.bottom_plate || f.side_containment || f.gravity || f.internal_damping);
}

class SingleEffect : public ::testing::TestWithParam<std::string> {};

TEST_P(SingleEffect, OnlyTheListedEffectIsOn) {
  const std::string& name = GetParam();
  const EffectFlags f = Flags(BuildText("[scene]\neffects = [\"" + name + "\"]\n"));
  EXPECT_EQ(f.vibration, name == "vibration");
  EXPECT_EQ(f.bottom_plate, name == "bottom_plate");
  EXPECT_EQ(f.side_containment, name == "side_containment");
  EXPECT_EQ(f.gravity, name == "gravity");
  EXPECT_EQ(f.internal_damping, name == "internal_damping");
}

TEST_P(SingleEffect, AllButTheOmittedEffectAreOn) {
  const std::string& omitted = GetParam();
  std::string list;
  for (const char* name : {"vibration", "bottom_plate", "side_containment", "gravity", "internal_damping"}) {
    if (name != omitted) list += std::string(list.empty() ? "" : ", ") + "\"" + name + "\"";
  }
  const EffectFlags f = Flags(BuildText("[scene]\neffects = [" + list + "]\n"));
  EXPECT_EQ(f.vibration, omitted != "vibration");
  EXPECT_EQ(f.bottom_plate, omitted != "bottom_plate");
  EXPECT_EQ(f.side_containment, omitted != "side_containment");
  EXPECT_EQ(f.gravity, omitted != "gravity");
  EXPECT_EQ(f.internal_damping, omitted != "internal_damping");
}

INSTANTIATE_TEST_SUITE_P(Effects, SingleEffect,
                         ::testing::Values("vibration", "bottom_plate", "side_containment", "gravity",
                                           "internal_damping"),
                         [](const auto& param_info) { return param_info.param; });

TEST(SceneEffects, TubeIsOnIffTheSectionExists) {
  EXPECT_FALSE(BuildText("[scene]\neffects = [\"gravity\"]\n").tube.enabled);
  EXPECT_TRUE(BuildText("[scene]\neffects = [\"gravity\"]\n[tube]\ndc = 30\n").tube.enabled);
  EXPECT_TRUE(BuildText("[scene]\neffects = [\"gravity\", \"tube\"]\n[tube]\n").tube.enabled);
}

TEST(SceneEffects, TubeListedWithoutSectionIsAnError) {
  const InputError e = CatchInputError([] { BuildText("[scene]\neffects = [\"tube\"]\n"); });
  EXPECT_EQ(e.key(), "scene.effects");
  EXPECT_EQ(e.line(), 2);
  EXPECT_TRUE(Contains(e.what(), "no [tube] section")) << e.what();
}

TEST(SceneEffects, UnknownEffectSuggestsNearest) {
  const InputError e = CatchInputError([] { BuildText("[scene]\neffects = [\"gravity\",\n  \"vibraton\"]\n"); });
  EXPECT_EQ(e.line(), 3);  // the element's own line
  EXPECT_TRUE(Contains(e.what(), "did you mean \"vibration\"?")) << e.what();
}

TEST(SceneMeasurements, AbsentListMeansNone) {
  const SceneDef d = BuildText("[scene]\nname = \"x\"\n");
  EXPECT_FALSE(d.measure.delta_z || d.measure.flow || d.measure.monitors || d.measure.energy);
}

TEST(SceneMeasurements, EachNameSetsItsFlag) {
  for (const std::string name : {"delta_z", "flow", "monitors", "energy"}) {
    const MeasureDef m = BuildText("[scene]\nmeasurements = [\"" + name + "\"]\n").measure;
    EXPECT_EQ(m.delta_z, name == "delta_z") << name;
    EXPECT_EQ(m.flow, name == "flow") << name;
    EXPECT_EQ(m.monitors, name == "monitors") << name;
    EXPECT_EQ(m.energy, name == "energy") << name;
  }
}

TEST(SceneMeasurements, SnapshotsNeedAnInterval) {
  EXPECT_NO_THROW(BuildText("[scene]\nmeasurements = [\"snapshots\"]\n[measure]\nsnapshot_every = 2\n"));
  EXPECT_NO_THROW(BuildText("[scene]\nmeasurements = [\"snapshots\"]\n[measure]\nsnapshot_phases = [0.5]\n"));
  const InputError e = CatchInputError([] { BuildText("[scene]\nmeasurements = [\"snapshots\"]\n"); });
  EXPECT_EQ(e.key(), "scene.measurements");
  EXPECT_TRUE(Contains(e.what(), "snapshot_every")) << e.what();
}

TEST(SceneMeasurements, DuplicateNameIsAnError) {
  const InputError e = CatchInputError([] { BuildText("[scene]\nmeasurements = [\"flow\", \"flow\"]\n"); });
  EXPECT_TRUE(Contains(e.what(), "listed twice")) << e.what();
}

}  // namespace
}  // namespace vibrobed::scene::testing
