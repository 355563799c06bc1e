// Case selection for `vibrobed rerun --where`: comparisons of case variables
// joined by && and || (&& binds tighter), e.g. "gamma==7 && omega==3".
// Variables: every axis by full key ("drive.gamma") or last part ("gamma"),
// gamma, omega, dc (the case's effective values), replica, case, status
// (pending, running, done, failed). Operators: == != < <= > >=.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

namespace vibrobed::campaign {

class WhereError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Variables of one case, by name.
using CaseVariables = std::map<std::string, double>;

class WhereFilter {
 public:
  // Throws WhereError naming the position of a syntax error or an unknown variable.
  WhereFilter(const std::string& expression, const std::vector<std::string>& known_variables);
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
