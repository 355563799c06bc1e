// Command-line text (paths, option values) in a message: control characters
// escaped and the length bounded, so that the message stays one line that the
// input cannot extend.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace vibrobed::app {

inline std::string Shown(std::string_view text, std::size_t max_chars = 1000) {
  std::string out;
  for (const char ch : text.substr(0, max_chars)) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += ch;
    }
  }
  return text.size() > max_chars ? out + "..." : out;
}

}  // namespace vibrobed::app
