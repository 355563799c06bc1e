// Replays every kept fuzzer input (crashes found and fixed, and interesting
// inputs) through the parsers: each must be accepted or rejected with an
// InputError, never crash (the sanitizer build runs this too).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "parser_targets.hpp"

namespace {

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int Replay(const char* folder, bool (*target)(std::string_view)) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(VIBROBED_FUZZ_CORPUS) / folder)) {
    SCOPED_TRACE(entry.path().string());
    target(Slurp(entry.path()));
    ++count;
  }
  return count;
}

TEST(FuzzCorpus, SceneInputsNeverCrash) { EXPECT_GT(Replay("scene", vibrobed::fuzz::FuzzScene), 10); }
TEST(FuzzCorpus, CampaignInputsNeverCrash) { EXPECT_GT(Replay("campaign", vibrobed::fuzz::FuzzCampaign), 10); }

// The fuzz target parses a scene's text alone, so a scene that takes its keys
// from a base scene (scene.base) is complete only with its base: those are
// covered by tests/scene/base_scene_test.cpp and tests/app/test_shipped_files.py.
TEST(FuzzCorpus, ShippedScenesAreAccepted) {
  int checked = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(VIBROBED_SOURCE_DIR) / "campaigns/scenes")) {
    const std::string text = Slurp(entry.path());
    if (text.find("\nbase = ") != std::string::npos) continue;
    EXPECT_TRUE(vibrobed::fuzz::FuzzScene(text)) << entry.path();
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

}  // namespace
