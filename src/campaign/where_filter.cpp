#include "where_filter.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>

namespace vibrobed::campaign {

double StatusCode(const std::string& name) {
  if (name == "pending") return 0;
  if (name == "running") return 1;
  if (name == "done") return 2;
  if (name == "failed") return 3;
  return -1;
}

namespace {
class Lexer {
 public:
  explicit Lexer(const std::string& text) : text_(text) {}
  void SkipSpace() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool AtEnd() {
    SkipSpace();
    return pos_ >= text_.size();
  }
  bool Accept(const std::string& token) {
    SkipSpace();
    if (text_.compare(pos_, token.size(), token) == 0) {
      pos_ += token.size();
      return true;
    }
    return false;
  }
  std::string Word() {
    SkipSpace();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_' ||
                                   text_[pos_] == '.' || text_[pos_] == '-' || text_[pos_] == '+')) {
      ++pos_;
    }
    if (start == pos_) Fail("expected a name or a number");
    return text_.substr(start, pos_ - start);
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw WhereError("--where '" + text_ + "': " + what + " at column " + std::to_string(pos_ + 1));
  }

 private:
  const std::string& text_;
  std::size_t pos_ = 0;
};
}  // namespace

WhereFilter::WhereFilter(const std::string& expression, const std::vector<std::string>& known) {
  Lexer lex(expression);
  if (lex.AtEnd()) lex.Fail("empty expression");
  any_of_all_.emplace_back();
  while (true) {
    Term term;
    term.variable = lex.Word();
    if (std::find(known.begin(), known.end(), term.variable) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      lex.Fail("unknown variable '" + term.variable + "' (known: " + list + ")");
    }
    for (const char* op : {"==", "!=", "<=", ">=", "<", ">"}) {
      if (lex.Accept(op)) {
        term.op = op;
        break;
      }
    }
    if (term.op.empty()) lex.Fail("expected one of == != < <= > >=");
    const std::string value = lex.Word();
    char* end = nullptr;
    term.value = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0') {
      term.value = StatusCode(value);
      if (term.variable != "status" || term.value < 0) lex.Fail("'" + value + "' is not a number");
    }
    any_of_all_.back().push_back(term);
    if (lex.AtEnd()) break;
    if (lex.Accept("&&")) continue;
    if (lex.Accept("||")) {
      any_of_all_.emplace_back();
      continue;
    }
    lex.Fail("expected && or ||");
  }
}

bool WhereFilter::Matches(const CaseVariables& variables) const {
  for (const auto& all : any_of_all_) {
    bool ok = true;
    for (const Term& t : all) {
      auto it = variables.find(t.variable);
      const double v = it == variables.end() ? 0.0 : it->second;
      // Axis values are compared with a relative tolerance: 7 matches 7.0 and 0.1 matches 0.1 + 1e-15.
      const double tol = 1e-9 * std::max(1.0, std::abs(t.value));
      const bool eq = std::abs(v - t.value) <= tol;
      bool r = false;
      if (t.op == "==")
        r = eq;
      else if (t.op == "!=")
        r = !eq;
      else if (t.op == "<")
        r = v < t.value && !eq;
      else if (t.op == "<=")
        r = v < t.value || eq;
      else if (t.op == ">")
        r = v > t.value && !eq;
      else if (t.op == ">=")
        r = v > t.value || eq;
      if (!r) {
        ok = false;
        break;
      }
    }
    if (ok) return true;
  }
  return false;
}

}  // namespace vibrobed::campaign
