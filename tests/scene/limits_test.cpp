// Input limits (include/vibrobed/scene/input_limits.hpp): hostile inputs that
// are too large to keep in tests/bad_inputs/ are made here, at their real size.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>

#include "scene_test_util.hpp"
#include "vibrobed/scene/campaign_file.hpp"
#include "vibrobed/scene/input_limits.hpp"

namespace vibrobed::scene::testing {
namespace {

const std::string kBase =
    "[scene]\nname = \"base\"\n[grains]\ncount = 50\n[tube]\ndc = 24\n[run]\nperiods = 4.0\ntransient_periods = 1\n";

std::string Repeat(std::string_view part, int n) {
  std::string s;
  s.reserve(part.size() * static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) s += part;
  return s;
}

InputError SceneError(const std::string& text) {
  return CatchInputError([&] { BuildText(text, "hostile.toml"); });
}

InputError CampaignError(const std::string& text) {
  return CatchInputError([&] { ParseCampaign(text, "hostile-campaign.toml", kBase); });
}

void ExpectOneLine(const InputError& e, std::string_view part) {
  const std::string message = e.what();
  EXPECT_TRUE(Contains(message, part)) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.find('\0'), std::string::npos);
  EXPECT_LT(message.size(), 3000U) << message.substr(0, 300);
}

// 100000 levels would overflow toml++'s stack (it recurses per dotted-key part
// and per header part): each form is refused before toml++ sees the text.
TEST(NestingLimit, HundredThousandLevelsInEveryForm) {
  const int n = 100000;
  const std::string dotted = Repeat("a.", n) + "a";
  ExpectOneLine(SceneError("[run]\n" + dotted + " = 1\n"), "nested deeper than 32 levels");
  ExpectOneLine(SceneError("[" + dotted + "]\n"), "nested deeper than 32 levels");
  ExpectOneLine(SceneError("[[" + dotted + "]]\n"), "nested deeper than 32 levels");
  ExpectOneLine(SceneError("x = " + Repeat("[", n) + Repeat("]", n) + "\n"), "nested deeper than 32 levels");
  ExpectOneLine(SceneError("x = " + Repeat("{a=", n) + "1" + Repeat("}", n) + "\n"), "nested deeper than 32 levels");
  ExpectOneLine(SceneError("x = " + Repeat("[{a=", n) + "1" + Repeat("}]", n) + "\n"), "nested deeper than 32 levels");
  const std::string campaign = "[campaign]\nscene = \"s.toml\"\n";
  ExpectOneLine(CampaignError(campaign + "[set]\n" + dotted + " = 1\n"), "hostile-campaign.toml:4: nested deeper");
  ExpectOneLine(CampaignError(campaign + "[axes]\n" + dotted + " = [1]\n"), "hostile-campaign.toml:4: nested deeper");
  ExpectOneLine(CampaignError(campaign + "[set." + dotted + "]\n"), "hostile-campaign.toml:3: nested deeper");
}

TEST(NestingLimit, CountsTheLineOfTheDeepPart) {
  const InputError e = SceneError("[run]\ndt = 0.001\n\n" + Repeat("a.", 40) + "a = 1\n");
  EXPECT_EQ(e.line(), 4) << e.what();
}

// At the limit is accepted by the scan (toml++ then parses it; the keys are unknown).
TEST(NestingLimit, ThirtyTwoLevelsPassTheScan) {
  const InputError e = SceneError("[run]\n" + Repeat("a.", 30) + "a = 1\n");  // [run] + 31 parts + value: 32
  EXPECT_FALSE(Contains(e.what(), "nested deeper")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "unknown key")) << e.what();
}

// Brackets, braces and dots inside strings and comments do not count.
void ExpectNotTooDeep(const std::string& text) {
  try {
    BuildText(text);
  } catch (const InputError& e) {
    EXPECT_FALSE(Contains(e.what(), "nested deeper")) << e.what();
  }
}

TEST(NestingLimit, StringsAndCommentsDoNotCount) {
  const std::string deep = Repeat("[{a.", 50);
  EXPECT_NO_THROW(BuildText("[scene]\nname = \"" + deep + "\"   # " + deep + "\n"));
  EXPECT_NO_THROW(BuildText("[scene]\nname = '" + deep + "'\n"));
  EXPECT_NO_THROW(BuildText("[scene]\nname = \"a\\\"[[[[\"\n"));
  EXPECT_NO_THROW(BuildText("[\"run\"]\n\"dt\" = 0.001\n"));
  // Multi-line strings (names with newlines are refused, later, for another reason).
  ExpectNotTooDeep("[scene]\nname = \"\"\"" + deep + "\n" + deep + "\"\"\"\n");
  ExpectNotTooDeep("[scene]\nname = '''" + deep + "\n\"\"\"''''\n[run]\ndt = 0.001\n");
  ExpectNotTooDeep("[scene]\nname = \"\"\"a\\\n" + deep + "\"\"\"\"\"\n[run]\ndt = 0.001\n");
}

TEST(KeyLimit, MoreThanTheLimitOfKeys) {
  std::string text = "[run]\n";
  for (int k = 0; k <= kMaxKeys; ++k) {  // stepwise: GCC 12 warns (-Wrestrict) on "lit" + std::string&&
    text += 'k';
    text += std::to_string(k);
    text += " = 1\n";
  }
  const InputError e = SceneError(text);
  ExpectOneLine(e, "more than 10000 keys");
  EXPECT_EQ(e.line(), kMaxKeys + 1);
}

TEST(KeyLimit, LongKeysAreRefusedAndNotShownWhole) {
  const std::string key(10'000, 'k');
  const InputError e = SceneError("[run]\n" + key + " = 1\n");
  ExpectOneLine(e, "key of 10000 characters, longer than the limit of 100");
  EXPECT_LT(std::string(e.what()).size(), 300U);
  // A long string value is shown cut short in a message about it.
  const InputError v = SceneError("[run]\nintegrator = \"" + std::string(500'000, 'x') + "\"\n");
  ExpectOneLine(v, "unknown integrator");
}

TEST(SizeLimit, TextOverOneMebibyte) {
  const std::string text = "[scene]\nname = \"" + std::string(kMaxInputBytes, 'n') + "\"\n";
  ExpectOneLine(SceneError(text), "larger than the limit of 1048576 bytes (1 MiB)");
  ExpectOneLine(CampaignError("# " + std::string(kMaxInputBytes, 'c') + "\n"), "larger than the limit");
}

TEST(SizeLimit, FileOverOneMebibyteIsNotRead) {
  const auto file = WriteTempFile("big.toml", "# " + std::string(2 * kMaxInputBytes, 'c') + "\n");
  const InputError e = CatchInputError([&] { SceneDocument::FromFile(file); });
  ExpectOneLine(e, "cannot open scene file: is 2097155 bytes, larger than the limit");
  const InputError c = CatchInputError([&] { LoadCampaign(file); });
  ExpectOneLine(c, "cannot open campaign file: is 2097155 bytes");
}

TEST(FileKind, FifoDirectoryAndDeviceAreRefusedWithoutBlocking) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "vibrobed_scene_tests";
  std::filesystem::create_directories(dir);
  const std::filesystem::path fifo = dir / "fifo.toml";
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ExpectOneLine(CatchInputError([&] { SceneDocument::FromFile(fifo); }), "is a FIFO (named pipe), not a regular file");
  ExpectOneLine(CatchInputError([&] { LoadCampaign(fifo); }), "is a FIFO (named pipe), not a regular file");
  ExpectOneLine(CatchInputError([&] { SceneDocument::FromFile(dir); }), "is a directory, not a regular file");
  ExpectOneLine(CatchInputError([&] { SceneDocument::FromFile("/dev/zero"); }), "is a device, not a regular file");
  // A campaign whose scene is a FIFO names the campaign's scene key.
  const auto campaign = WriteTempFile("fifo_campaign.toml", "[campaign]\nscene = \"fifo.toml\"\n");
  const InputError e = CatchInputError([&] { LoadCampaign(campaign); });
  EXPECT_EQ(e.key(), "campaign.scene");
  ExpectOneLine(e, "is a FIFO");
  std::filesystem::remove(fifo);
}

// Control characters in any part of a message are escaped: one line, whole.
TEST(Messages, ControlCharactersAreEscaped) {
  const InputError nul = SceneError(std::string("[run]\n\"a\\u0000b\" = 1\n"));
  ExpectOneLine(nul, "key 'run.a\\0b': unknown key");
  const InputError e("a\nb.toml", 3, std::string("k\0k", 3), "why\r\nnot\x1b[31m");
  EXPECT_STREQ(e.what(), "a\\nb.toml:3: key 'k\\0k': why\\r\\nnot\\x1b[31m");
  const InputError name = SceneError("[scene]\nname = \"x\\ny\"\n");
  ExpectOneLine(name, "key 'scene.name': must not contain control characters");
  const InputError raw = SceneError(std::string("[run]\ndt = 0.001\x01\n"));
  ExpectOneLine(raw, "TOML syntax error");
}

TEST(Names, BoundedLength) {
  EXPECT_NO_THROW(BuildText("[scene]\nname = \"" + std::string(kMaxNameLength, 'n') + "\"\n"));
  ExpectOneLine(SceneError("[scene]\nname = \"" + std::string(kMaxNameLength + 1, 'n') + "\"\n"),
                "201 characters, longer than the limit of 200");
  ExpectOneLine(CampaignError("[campaign]\nname = \"" + std::string(100'000, 'c') + "\"\nscene = \"s.toml\"\n"),
                "key 'campaign.name': 100000 characters, longer than the limit of 200");
  ExpectOneLine(CampaignError("[campaign]\nname = \"a\\u0000b\"\nscene = \"s.toml\"\n"),
                "must not contain control characters");
  ExpectOneLine(CampaignError("[campaign]\nscene = \"s.toml\"\noutput = \"a\\nb.h5\"\n"),
                "key 'campaign.output': must not contain control characters");
}

TEST(Names, TheDefaultCampaignNameIsCheckedToo) {
  const InputError e =
      CatchInputError([] { ParseCampaign("[campaign]\nscene = \"s.toml\"\n", "dir/bad\nname.toml", kBase); });
  EXPECT_EQ(e.key(), "campaign.name");
  ExpectOneLine(e, "the default name, the campaign file's name without extension: must not contain control characters");
  EXPECT_NO_THROW(ParseCampaign("[campaign]\nname = \"ok\"\nscene = \"s.toml\"\n", "dir/bad\nname.toml", kBase));
}

// Class 8: each of these gives a case of 0 or ~1e300 steps, wall discs or cells.
TEST(PhysicalSense, AbsurdMagnitudesAreRefused) {
  for (const char* key : {"run.dt", "drive.omega", "run.periods", "vessel.spacing", "tube.hc", "init.fill_height",
                          "vessel.width", "grains.centre_radius", "contact.k", "init.drag_time"}) {
    for (const char* value : {"1e-300", "1e308", "-1e308"}) {
      SCOPED_TRACE(std::string(key) + " = " + value);
      SceneDocument doc = SceneDocument::FromText(kBase, "base.toml");
      const InputError e = CatchInputError([&] { doc.Set(key, value, "--set"); });
      EXPECT_EQ(e.key(), key);
    }
  }
}

TEST(PhysicalSense, DerivedCountsNameTheKeyToBlame) {
  struct Case {
    const char* text;
    const char* key;
    const char* part;
  };
  for (const Case& c : std::initializer_list<Case>{
           {"[run]\ndt = 1e-7\n", "run.dt", "more than the limit of 1e+09 steps per case"},
           {"[drive]\nomega = 1e-6\n", "drive.omega", "more than the limit of 1e+09 steps per case"},
           {"[init]\npreshake_periods = 2000000000\n", "init.preshake_periods", "steps per case"},
           {"[drive]\nomega = 5000.0\n", "drive.omega", "fewer than the 10 needed"},
           {"[tube]\nhc = 1e7\n", "tube.hc", "more than the limit of 100000"},
           {"[init]\nfill_height = 1e7\n", "init.fill_height", "more than the limit of 100000"},
           {"[vessel]\nwalls = \"none\"\nheight = 1e7\n", "vessel.height", "flow grid"},
           {"[grains]\ncentre_radius = 0.001\n[vessel]\nwalls = \"flat\"\n", "grains.centre_radius", "flow grid"},
       }) {
    SCOPED_TRACE(c.text);
    const InputError e = SceneError(c.text);
    EXPECT_EQ(e.key(), c.key) << e.what();
    ExpectOneLine(e, c.part);
  }
}

TEST(PhysicalSense, ShippedScaleIsFarFromTheLimits) {
  EXPECT_NO_THROW(BuildText("[run]\nperiods = 4000.0\n"));
  EXPECT_NO_THROW(BuildText("[drive]\nomega = 20.0\n"));
  EXPECT_NO_THROW(BuildText("[run]\ndt = 2e-5\n"));
}

TEST(GridLimit, TwoToTheSixtyFourPointsDoNotWrapToZero) {
  std::string text = "[campaign]\nscene = \"s.toml\"\n[axes]\n";
  const char* keys[] = {"drive.gamma", "drive.omega",   "drive.ramp_periods", "contact.gamma",
                        "plate.k",     "containment.k", "gravity.g",          "run.torn_strain"};
  for (const char* key : keys) {
    text += std::string("\"") + key + "\" = [";
    for (int v = 1; v <= 256; ++v) text += std::to_string(v) + ".0, ";
    text += "]\n";
  }
  const InputError e = CampaignError(text);
  EXPECT_EQ(e.key(), "axes");
  EXPECT_EQ(e.line(), 4);
  ExpectOneLine(e, "more than 2^64 - 1 cases, more than the limit of 100000 cases per campaign");
}

TEST(GridLimit, ReplicasCountTowardsTheCases) {
  const std::string axes = "[axes]\n\"drive.gamma\" = [5.0, 6.0, 7.0, 8.0]\n";
  EXPECT_NO_THROW(ParseCampaign("[campaign]\nscene = \"s.toml\"\nreplicas = 25000\n" + axes, "c.toml", kBase));
  ExpectOneLine(CampaignError("[campaign]\nscene = \"s.toml\"\nreplicas = 25001\n" + axes),
                "4 grid points x 25001 replicas = 100004 cases, more than the limit of 100000");
}

TEST(CampaignSeeds, RunSeedIsRefusedEverywhereInACampaign) {
  const std::string head = "[campaign]\nscene = \"s.toml\"\n";
  for (const std::string& part :
       {std::string("[set]\n\"run.seed\" = 4\n"), std::string("[set]\nrun.seed = 4\n"),
        std::string("[axes]\n\"run.seed\" = [1, 2]\n"),
        std::string("[axes]\n\"drive.gamma\" = [5.0]\n[[override]]\nwhere = { \"drive.gamma\" = 5.0 }\n"
                    "set = { \"run.seed\" = 3 }\n")}) {
    SCOPED_TRACE(part);
    const InputError e = CampaignError(head + part);
    EXPECT_EQ(e.key(), "run.seed");
    ExpectOneLine(e, "each case's seed comes from campaign.seed");
  }
}

// An axis value is checked against the bounds with the base scene; a value that
// only breaks another cross-field rule still makes a (failing) case.
TEST(CampaignBounds, AxisValuesAreCheckedOneByOne) {
  const std::string head = "[campaign]\nscene = \"s.toml\"\n[axes]\n";
  const InputError e = CampaignError(head + "\"drive.omega\" = [\n3.0,\n4000.0,\n]\n");
  EXPECT_EQ(e.key(), "drive.omega");
  EXPECT_EQ(e.line(), 6);
  ExpectOneLine(e, "fewer than the 10 needed");
  const InputError d = CampaignError(head + "\"run.dt\" = [1e-3, 1e-8]\n");
  EXPECT_EQ(d.key(), "run.dt");
  ExpectOneLine(d, "steps per case");
  EXPECT_NO_THROW(
      ParseCampaign(head + "\"run.dt\" = [1e-3, 0.05]\n", "c.toml", kBase));  // 0.05: unstable, a failed case
}

}  // namespace
}  // namespace vibrobed::scene::testing
