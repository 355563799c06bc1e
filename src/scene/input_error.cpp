#include <fmt/format.h>

#include "toml_limits.hpp"
#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::scene {
namespace {

// Parts that come from the input are bounded and have their control characters
// escaped: what() stays one line (a NUL does not cut it short, a newline in a
// name cannot start a second line) and a 10 MB key does not make a 10 MB message.
constexpr std::size_t kMaxShownFile = 1000;
constexpr std::size_t kMaxShownKey = 200;
constexpr std::size_t kMaxShownReason = 2000;

// "FILE:LINE: key 'a.b': reason", the ":LINE" left out when the line is 0 and
// the "key '...': " part when there is no key (syntax errors, unreadable files).
std::string Compose(const std::string& file, int line, const std::string& key, const std::string& reason) {
  std::string text = file.empty() ? std::string("<input>") : detail::Printable(file, kMaxShownFile);
  if (line > 0) text += fmt::format(":{}", line);
  text += ": ";
  if (!key.empty()) text += fmt::format("key '{}': ", detail::Printable(key, kMaxShownKey));
  text += detail::Printable(reason, kMaxShownReason);
  return text;
}

}  // namespace

InputError::InputError(std::string file, int line, std::string key, const std::string& reason)
    : std::runtime_error(Compose(file, line, key, reason)), file_(std::move(file)), line_(line), key_(std::move(key)) {}

}  // namespace vibrobed::scene
