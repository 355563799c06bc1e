// Case selection for `vibrobed rerun --where`: comparisons of case variables
// joined by && and || (&& binds tighter), e.g. "drive.gamma==7 && omega==3".
// Variables (docs/CAMPAIGNS.md): every axis by its full key ("contact.gamma"),
// the built-in drive.gamma, drive.omega and tube.dc (the case's effective
// values), replica, case and status (pending, running, done, failed,
// reserved). A short name (the last part of a key, and gamma, omega and dc
// for the built-ins) works only when exactly one of those keys ends in it;
// otherwise the expression is refused with the candidates.
// Operators: == != < <= > >=. A boolean or string axis compares by value
// (tube.columns==false, tube.walls=="flat" or flat), == and != only.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <cstdint>
#include <string>
#include <vector>

namespace vibrobed::campaign {

class WhereError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Variables of one case, by full name.
using CaseVariables = std::map<std::string, double>;

// The names an expression may use: full names, and short names that resolve
// to exactly one full name (or to several: refused).
struct WhereVocabulary {
  std::vector<std::string> full;
  std::map<std::string, std::vector<std::string>> short_names;  // short -> candidate full names
  // Axes with non-numeric values: each value's TOML text by index (the number
  // /grid/params stores for it), "" for a number (see axis_text.hpp).
  std::map<std::string, std::vector<std::string>> axis_texts;
};

// The vocabulary of a campaign with these axis keys (and texts, AxisValueTexts).
WhereVocabulary CampaignWhereVocabulary(const std::vector<std::string>& axis_keys,
                                        const std::map<std::string, std::vector<std::string>>& axis_texts = {});

// Variables of one case by full name: the built-ins, then the axes.
CaseVariables CaseWhereVariables(const std::vector<std::string>& axis_keys, const std::vector<double>& params,
                                 double gamma, double omega, double dc, int replica, std::int64_t case_id, int status);

class WhereFilter {
 public:
  // Throws WhereError naming the position of a syntax error, an unknown
  // variable or an ambiguous short name (with its candidates).
  WhereFilter(const std::string& expression, const WhereVocabulary& vocabulary);
  bool Matches(const CaseVariables& variables) const;

 private:
  struct Term {
    std::string variable;
    std::string op;
    double value;
  };
  std::vector<std::vector<Term>> any_of_all_;  // OR of ANDs
};

// Numeric codes used for status comparisons.
double StatusCode(const std::string& name);

}  // namespace vibrobed::campaign
