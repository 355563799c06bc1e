#include "vibrobed/core/case_result.hpp"

namespace vibrobed {

const char* StatusName(CaseStatus status) {
  const auto code = static_cast<std::size_t>(status);
  // The names are literals, so data() is NUL-terminated.
  return code < kCaseStatusNames.size() ? kCaseStatusNames[code].data() : "unknown";
}

std::optional<CaseStatus> StatusFromName(std::string_view name) {
  for (std::size_t code = 0; code < kCaseStatusNames.size(); ++code) {
    if (kCaseStatusNames[code] == name) return static_cast<CaseStatus>(code);
  }
  return std::nullopt;
}

std::string StatusEnumText() {
  std::string text;
  for (std::size_t code = 0; code < kCaseStatusNames.size(); ++code) {
    if (code > 0) text += '\n';
    text += std::to_string(code) + ' ' + std::string(kCaseStatusNames[code]);
  }
  return text;
}

}  // namespace vibrobed
