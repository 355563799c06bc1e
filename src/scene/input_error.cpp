#include <fmt/format.h>

#include <algorithm>

#include "vibrobed/scene/scene_file.hpp"

namespace vibrobed::scene {
namespace {

// what() must stay one line whatever the parts contain.
std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::erase(text, '\r');
  return text;
}

// "FILE:LINE: key 'a.b': reason", the ":LINE" left out when the line is 0 and
// the "key '...': " part when there is no key (syntax errors, unreadable files).
std::string Compose(const std::string& file, int line, const std::string& key, const std::string& reason) {
  std::string text = file.empty() ? std::string("<input>") : file;
  if (line > 0) text += fmt::format(":{}", line);
  text += ": ";
  if (!key.empty()) text += fmt::format("key '{}': ", key);
  text += reason;
  return OneLine(std::move(text));
}

}  // namespace

InputError::InputError(std::string file, int line, std::string key, const std::string& reason)
    : std::runtime_error(Compose(file, line, key, reason)), file_(std::move(file)), line_(line), key_(std::move(key)) {}

}  // namespace vibrobed::scene
