#include "vibrobed/campaign/test_pause.hpp"

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

namespace vibrobed::campaign {

void TestPause(std::string_view point) {
  const char* spec = std::getenv("VIBROBED_TEST_PAUSE");
  if (spec == nullptr) return;
  const std::string text(spec);
  const std::string key = std::string(point) + "=";
  for (std::size_t at = 0; (at = text.find(key, at)) != std::string::npos; at += key.size()) {
    if (at != 0 && text[at - 1] != ',') continue;
    const double seconds = std::strtod(text.c_str() + at + key.size(), nullptr);
    if (seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    return;
  }
}

}  // namespace vibrobed::campaign
