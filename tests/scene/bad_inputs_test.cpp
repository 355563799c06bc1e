// Every file of tests/bad_inputs/ must fail with an InputError whose message
// names the file, the line marked "# <-- error" (if any), the key given in a
// "# key:" comment (if any) and the text of its "# expect:" comment.
// Files named campaign_*.toml are loaded as campaigns, the rest as scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scene_test_util.hpp"
#include "vibrobed/scene/campaign_file.hpp"

namespace vibrobed::scene::testing {
namespace {

std::filesystem::path BadInputsDir() { return SourceDir() / "tests" / "bad_inputs"; }

std::vector<std::string> BadInputNames() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(BadInputsDir())) {
    if (entry.path().extension() == ".toml") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

struct Expectation {
  std::string expect;
  std::string key;
  int line = 0;
};

std::string Trimmed(std::string s) {
  s.erase(0, s.find_first_not_of(' '));
  s.erase(s.find_last_not_of(" \r") + 1);
  return s;
}

Expectation ReadExpectation(const std::filesystem::path& file) {
  Expectation x;
  std::ifstream in(file);
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (text.rfind("# expect:", 0) == 0) x.expect = Trimmed(text.substr(9));
    if (text.rfind("# key:", 0) == 0) x.key = Trimmed(text.substr(6));
    if (text.find("# <-- error") != std::string::npos) x.line = line;
  }
  return x;
}

class BadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(BadInput, FailsWithAClearMessage) {
  const std::filesystem::path file = BadInputsDir() / GetParam();
  const Expectation x = ReadExpectation(file);
  ASSERT_FALSE(x.expect.empty()) << file << " has no '# expect:' line";
  ASSERT_GT(x.line, 0) << file << " marks no line with '# <-- error'";
  const bool is_campaign = GetParam().rfind("campaign_", 0) == 0;
  const InputError e = CatchInputError([&] {
    if (is_campaign) {
      LoadCampaign(file);
    } else {
      LoadScene(file, {});
    }
  });
  const std::string message = e.what();
  EXPECT_TRUE(Contains(message, GetParam())) << message;
  EXPECT_EQ(e.line(), x.line) << message;
  std::string line_marker = ":";  // built stepwise: GCC 12 warns (-Wrestrict) on "lit" + std::string&&
  line_marker += std::to_string(x.line);
  line_marker += ": ";
  EXPECT_TRUE(Contains(message, line_marker)) << message;
  if (!x.key.empty()) {
    EXPECT_EQ(e.key(), x.key) << message;
    EXPECT_TRUE(Contains(message, "key '" + x.key + "'")) << message;
  }
  EXPECT_TRUE(Contains(message, x.expect)) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

std::string TestName(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = std::filesystem::path(info.param).stem().string();
  std::replace_if(
      name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(BadInputNames()), TestName);

TEST(BadInputCorpus, IsLargeEnough) { EXPECT_GE(BadInputNames().size(), 25U); }

}  // namespace
}  // namespace vibrobed::scene::testing
