// Private: bounds checked on TOML text before toml++ sees it, and on files
// before they are read. toml++ parses dotted keys and table headers
// recursively, so a deep enough input overflows the stack before any tree
// exists to inspect: the depth is measured on the raw text instead.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace vibrobed::scene::detail {

struct TextProblem {
  int line = 0;
  std::string reason;
};

// Size, nesting depth (tables, dotted keys, arrays, inline tables) and the
// number of keys of a TOML text. Conservative: it may count a little more
// depth than toml++ builds, never less. nullopt when within the limits.
std::optional<TextProblem> ScanTomlLimits(std::string_view text);

// A file's whole text, or why it cannot be read: missing, not a regular file
// (a directory, FIFO or device is refused without being opened, so nothing
// blocks), or larger than kMaxInputBytes (checked before reading).
struct FileText {
  std::optional<std::string> text;
  std::string problem;  // set when text is empty
};
FileText ReadInputFile(const std::filesystem::path& file);

// `text` with control characters escaped (\n, \t, \0, \xNN) and cut to
// `max_chars` with "..." so that it can be shown on one line of a message.
std::string Printable(std::string_view text, std::size_t max_chars = 200);

}  // namespace vibrobed::scene::detail
