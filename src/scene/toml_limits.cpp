#include "toml_limits.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "vibrobed/scene/input_limits.hpp"

namespace vibrobed::scene::detail {
namespace {

// Walks the text once, tracking only what can nest: [headers], dotted keys,
// arrays and inline tables. Strings and comments are skipped (their brackets
// and dots do not count); anything malformed is left for toml++ to report.
class LimitScanner {
 public:
  explicit LimitScanner(std::string_view text) : s_(text) {}

  std::optional<TextProblem> Run() {
    while (i_ < s_.size() && !problem_) Step();
    return problem_;
  }

 private:
  enum class Kind { kArray, kInlineTable };
  struct Frame {
    Kind kind;
    int depth;  // depth of the container itself
  };

  void Step() {
    const char c = s_[i_];
    if (c == '\n') {
      ++line_;
      ++i_;
      if (stack_.empty()) StartEntry();
      return;
    }
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i_;
      return;
    }
    if (c == '#') {
      while (i_ < s_.size() && s_[i_] != '\n') ++i_;
      return;
    }
    if (c == '"' || c == '\'') {
      SkipString(c);
      line_start_ = false;
      return;
    }
    if (key_position_) {
      KeyChar(c);
    } else {
      ValueChar(c);
    }
  }

  void StartEntry() {
    key_position_ = true;
    key_dots_ = 0;
    line_start_ = stack_.empty();
  }

  int Base() const { return stack_.empty() ? table_depth_ : stack_.back().depth; }

  bool TooDeep(int depth) {
    if (depth <= kMaxNestingDepth) return false;
    problem_ = TextProblem{line_, fmt::format("nested deeper than {} levels (tables, dotted keys, arrays and inline "
                                              "tables together); the limit is {}",
                                              kMaxNestingDepth, kMaxNestingDepth)};
    return true;
  }

  bool CountKey() {
    if (++keys_ <= kMaxKeys) return false;
    problem_ = TextProblem{
        line_, fmt::format("more than {} keys and tables in one file; the limit is {}", kMaxKeys, kMaxKeys)};
    return true;
  }

  void KeyChar(char c) {
    if (c == '[' && line_start_ && stack_.empty()) {
      Header();
      return;
    }
    line_start_ = false;
    ++i_;
    if (c == '.') {
      ++key_dots_;
      TooDeep(Base() + key_dots_ + 1);
    } else if (c == '=') {
      if (CountKey()) return;
      value_depth_ = Base() + key_dots_ + 1;
      if (TooDeep(value_depth_)) return;
      key_position_ = false;
    } else if (c == '}' && !stack_.empty() && stack_.back().kind == Kind::kInlineTable) {
      Pop();  // an empty inline table, or a trailing comma (toml++ refuses that)
    }
  }

  // [a.b.c] or [[a.b.c]]: the table's depth is its number of parts (+1 for an array of tables).
  void Header() {
    ++i_;
    int depth = 1;
    if (i_ < s_.size() && s_[i_] == '[') {
      ++depth;
      ++i_;
    }
    while (i_ < s_.size() && s_[i_] != ']' && s_[i_] != '\n') {
      const char c = s_[i_];
      if (c == '"' || c == '\'') {
        SkipString(c);
        continue;
      }
      if (c == '.' && TooDeep(++depth)) return;
      ++i_;
    }
    if (CountKey() || TooDeep(depth)) return;
    table_depth_ = depth;
    key_position_ = false;  // the rest of the line is "]", "]]" or a comment
    line_start_ = false;
  }

  void ValueChar(char c) {
    ++i_;
    if (c == '[' || c == '{') {
      const bool element = !stack_.empty() && stack_.back().kind == Kind::kArray;
      const int depth = element ? stack_.back().depth + 1 : value_depth_;
      if (TooDeep(depth)) return;
      stack_.push_back({c == '[' ? Kind::kArray : Kind::kInlineTable, depth});
      if (c == '{') {
        key_position_ = true;
        key_dots_ = 0;
      }
    } else if ((c == ']' && !stack_.empty() && stack_.back().kind == Kind::kArray) ||
               (c == '}' && !stack_.empty() && stack_.back().kind == Kind::kInlineTable)) {
      Pop();
    } else if (c == ',' && !stack_.empty() && stack_.back().kind == Kind::kInlineTable) {
      key_position_ = true;
      key_dots_ = 0;
    }
  }

  void Pop() {
    stack_.pop_back();
    key_position_ = false;  // after a container comes "," or the end of the value
  }

  // Past the string opened by s_[i_] (basic or literal, one line or multi-line).
  void SkipString(char quote) {
    const bool basic = quote == '"';
    const bool multi = s_.compare(i_, 3, std::string(3, quote)) == 0;
    i_ += multi ? 3 : 1;
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (basic && c == '\\') {
        if (i_ + 1 < s_.size() && s_[i_ + 1] == '\n') ++line_;
        i_ += 2;
        continue;
      }
      if (c == '\n') {
        if (!multi) return;  // unterminated: toml++ reports it
        ++line_;
      }
      if (c == quote && (!multi || s_.compare(i_, 3, std::string(3, quote)) == 0)) {
        i_ += multi ? 3 : 1;
        // Up to two more quotes belong to a multi-line string's content.
        for (int k = 0; multi && k < 2 && i_ < s_.size() && s_[i_] == quote; ++k) ++i_;
        return;
      }
      ++i_;
    }
  }

  std::string_view s_;
  std::size_t i_ = 0;
  int line_ = 1;
  std::vector<Frame> stack_;
  int table_depth_ = 0;
  int value_depth_ = 0;
  int key_dots_ = 0;
  int keys_ = 0;
  bool key_position_ = true;
  bool line_start_ = true;
  std::optional<TextProblem> problem_;
};

std::string FileTypeName(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string TooLarge(std::uintmax_t bytes) {
  return fmt::format("is {} bytes, larger than the limit of {} bytes (1 MiB) for an input file", bytes, kMaxInputBytes);
}

}  // namespace

std::optional<TextProblem> ScanTomlLimits(std::string_view text) {
  if (text.size() > kMaxInputBytes) return TextProblem{0, TooLarge(text.size())};
  return LimitScanner(text).Run();
}

FileText ReadInputFile(const std::filesystem::path& file) {
  // stat first: opening a FIFO or some devices blocks or has side effects.
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return {std::nullopt, std::strerror(errno)};
  if (!S_ISREG(st.st_mode)) return {std::nullopt, fmt::format("is {}, not a regular file", FileTypeName(st.st_mode))};
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxInputBytes) {
    return {std::nullopt, TooLarge(static_cast<std::uintmax_t>(st.st_size))};
  }
  // O_NONBLOCK: if the path was swapped for a FIFO since the stat, open does not wait for a writer.
  const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return {std::nullopt, std::strerror(errno)};
  FileText result;
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    result.problem = "is not a regular file";
  } else {
    std::string text;
    char buffer[65536];
    while (true) {
      const ssize_t n = ::read(fd, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        result.problem = std::strerror(errno);
        break;
      }
      if (n == 0) {
        result.text = std::move(text);
        break;
      }
      text.append(buffer, static_cast<std::size_t>(n));
      if (text.size() > kMaxInputBytes) {  // grew since the stat
        result.problem = TooLarge(text.size());
        break;
      }
    }
  }
  ::close(fd);
  return result;
}

std::string Printable(std::string_view text, std::size_t max_chars) {
  std::string out;
  std::size_t shown = 0;
  for (const char ch : text) {
    if (shown >= max_chars) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == 0) {
      out += "\\0";
    } else if (c < 0x20 || c == 0x7f) {
      out += fmt::format("\\x{:02x}", c);
    } else {
      out += ch;
    }
    ++shown;
  }
  return out;
}

}  // namespace vibrobed::scene::detail
