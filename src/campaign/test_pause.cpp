#include "test_pause.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

namespace vibrobed::campaign {

namespace {

// A gate file makes a test independent of how fast the machine is: the run
// holds at the point until the test has done what it needs done meanwhile.
// Capped, so a test that dies without opening the gate cannot hang a job.
void WaitForFile(const std::filesystem::path& gate) {
  constexpr auto kMaxWait = std::chrono::seconds(300);
  const auto until = std::chrono::steady_clock::now() + kMaxWait;
  std::error_code ec;
  while (!std::filesystem::exists(gate, ec) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

void TestPause(std::string_view point) {
  const char* spec = std::getenv("VIBROBED_TEST_PAUSE");
  if (spec == nullptr) return;
  const std::string text(spec);
  const std::string key = std::string(point) + "=";
  for (std::size_t at = 0; (at = text.find(key, at)) != std::string::npos; at += key.size()) {
    if (at != 0 && text[at - 1] != ',') continue;
    const std::size_t begin = at + key.size();
    if (begin < text.size() && text[begin] == '/') {
      WaitForFile(text.substr(begin, text.find(',', begin) - begin));
      return;
    }
    const double seconds = std::strtod(text.c_str() + begin, nullptr);
    if (seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    return;
  }
}

}  // namespace vibrobed::campaign
