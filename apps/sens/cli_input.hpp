// sens CLI: turning command-line strings into numbers and a Problem, with errors that name the bad
// value.
#pragma once

#include <map>
#include <optional>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <string>
#include <vector>

namespace sens::cli {

// A finite double, or an Error naming `what` and the text.
double parse_number(const std::string& text, const std::string& what);
// "x1,x2,..." -> doubles.
std::vector<double> parse_list(const std::string& text, const std::string& what);
// "KEY=VALUE" -> (KEY, VALUE); Error naming `what` when there is no '=' or an empty key.
std::pair<std::string, std::string> parse_key_value(const std::string& text, const std::string& what);

// The problem flags shared by `propagate` and `validate`.
struct ProblemArgs {
  std::string state, elements, control;
  double tof = 0.0, t0 = 0.0;
  std::string rtol = "1e-14", atol = "1e-14";
  int order = 1;
  std::vector<std::string> params, options;
};

// Builds the Problem: the model's parameters from their defaults and --param, x0 from --state or
// --elements (which needs a cartesian_mu model).
Problem build_problem(const Dynamics& dynamics, const ProblemArgs& args);

}  // namespace sens::cli
