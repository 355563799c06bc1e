#include "where_filter.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <optional>

#include "vibrobed/core/case_result.hpp"

namespace vibrobed::campaign {

double StatusCode(const std::string& name) {
  const std::optional<CaseStatus> status = StatusFromName(name);
  return status ? static_cast<double>(*status) : -1.0;
}

namespace {
// The built-in variables: the case's effective drive Gamma, omega and tube Dc.
constexpr std::pair<const char*, const char*> kBuiltins[] = {
    {"gamma", "drive.gamma"}, {"omega", "drive.omega"}, {"dc", "tube.dc"}};
}  // namespace

WhereVocabulary CampaignWhereVocabulary(const std::vector<std::string>& axis_keys,
                                        const std::map<std::string, std::vector<std::string>>& axis_texts) {
  WhereVocabulary v;
  v.axis_texts = axis_texts;
  auto add = [&v](const std::string& full, const std::string& short_name) {
    if (std::find(v.full.begin(), v.full.end(), full) == v.full.end()) v.full.push_back(full);
    auto& candidates = v.short_names[short_name];
    if (std::find(candidates.begin(), candidates.end(), full) == candidates.end()) candidates.push_back(full);
  };
  for (const auto& [short_name, full] : kBuiltins) add(full, short_name);
  for (const auto& key : axis_keys) add(key, key.substr(key.rfind('.') + 1));
  for (const char* name : {"replica", "case", "status"}) add(name, name);
  return v;
}

CaseVariables CaseWhereVariables(const std::vector<std::string>& axis_keys, const std::vector<double>& params,
                                 double gamma, double omega, double dc, int replica, std::int64_t case_id, int status) {
  CaseVariables v;
  v["drive.gamma"] = gamma;
  v["drive.omega"] = omega;
  v["tube.dc"] = dc;
  v["replica"] = replica;
  v["case"] = static_cast<double>(case_id);
  v["status"] = status;
  for (std::size_t a = 0; a < axis_keys.size() && a < params.size(); ++a) v[axis_keys[a]] = params[a];
  return v;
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
  // A word, or a quoted string ("flat" or 'flat') without its quotes.
  std::string Value() {
    SkipSpace();
    if (pos_ >= text_.size() || (text_[pos_] != '"' && text_[pos_] != '\'')) return Word();
    const std::size_t close = text_.find(text_[pos_], pos_ + 1);
    if (close == std::string::npos) Fail("unterminated string");
    const std::size_t start = pos_ + 1;
    pos_ = close + 1;
    return text_.substr(start, close - start);
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw WhereError("--where '" + text_ + "': " + what + " at column " + std::to_string(pos_ + 1));
  }

 private:
  const std::string& text_;
  std::size_t pos_ = 0;
};
}  // namespace

namespace {
// The number /grid/params stores for `value` of an axis with non-numeric values
// (`texts`, by index): the index of a boolean or string, or a number as itself
// when the axis also has numbers. A string matches quoted or bare ("flat", flat).
double AxisValueIndex(const Lexer& lex, const std::string& variable, const std::string& op, const std::string& value,
                      const std::vector<std::string>& texts) {
  bool has_numbers = false;
  std::string listed;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    if (texts[i].empty()) {
      has_numbers = true;
      continue;
    }
    listed += (listed.empty() ? "" : ", ") + texts[i];
    if (texts[i] == value) {
      if (op != "==" && op != "!=") lex.Fail("'" + variable + "' = " + texts[i] + " compares only with == or !=");
      return static_cast<double>(i);
    }
  }
  char* end = nullptr;
  const double number = std::strtod(value.c_str(), &end);
  if (has_numbers && end != value.c_str() && *end == '\0') return number;
  lex.Fail("'" + value + "' is not a value of " + variable + " (values: " + listed + (has_numbers ? ", numbers" : "") +
           ")");
}
}  // namespace

WhereFilter::WhereFilter(const std::string& expression, const WhereVocabulary& vocabulary) {
  Lexer lex(expression);
  if (lex.AtEnd()) lex.Fail("empty expression");
  any_of_all_.emplace_back();
  while (true) {
    Term term;
    term.variable = lex.Word();
    const auto& full = vocabulary.full;
    if (std::find(full.begin(), full.end(), term.variable) == full.end()) {
      const auto it = vocabulary.short_names.find(term.variable);
      if (it == vocabulary.short_names.end()) {
        std::string list;
        for (const auto& k : full) list += (list.empty() ? "" : ", ") + k;
        lex.Fail("unknown variable '" + term.variable + "' (known: " + list + ")");
      }
      if (it->second.size() > 1) {
        std::string list;
        for (const auto& k : it->second) list += (list.empty() ? "" : ", ") + k;
        lex.Fail("'" + term.variable + "' is ambiguous: it may mean " + list + "; write the full key");
      }
      term.variable = it->second.front();
    }
    for (const char* op : {"==", "!=", "<=", ">=", "<", ">"}) {
      if (lex.Accept(op)) {
        term.op = op;
        break;
      }
    }
    if (term.op.empty()) lex.Fail("expected one of == != < <= > >=");
    const std::string value = lex.Value();
    if (const auto texts = vocabulary.axis_texts.find(term.variable); texts != vocabulary.axis_texts.end()) {
      term.value = AxisValueIndex(lex, term.variable, term.op, value, texts->second);
    } else {
      char* end = nullptr;
      term.value = std::strtod(value.c_str(), &end);
      if (end == value.c_str() || *end != '\0') {
        term.value = StatusCode(value);
        if (term.variable != "status" || term.value < 0) lex.Fail("'" + value + "' is not a number");
      }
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
