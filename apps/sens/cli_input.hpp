// sens CLI: turning command-line strings into numbers and a Problem, with errors that name the bad
// value.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <string>
#include <vector>

namespace sens::cli {

// A finite double read by the library's one rule (sens/parse.hpp), or an Error naming `what`.
double parse_number(const std::string& text, const std::string& what);
// "x1,x2,..." -> doubles, each named "<what> component <index>".
std::vector<double> parse_list(const std::string& text, const std::string& what);
// "KEY=VALUE" -> (KEY, VALUE); Error naming `what` when there is no '=' or an empty key.
std::pair<std::string, std::string> parse_key_value(const std::string& text, const std::string& what);
// Repeated KEY=VALUE flags -> a map; a key given twice is an Error naming it.
std::map<std::string, std::string> parse_key_values(const std::vector<std::string>& items, const std::string& what);

// The problem flags shared by `propagate` and `validate`.
struct ProblemArgs {
  std::string state, elements, control;
  std::string tof, t0 = "0";
  std::string rtol = "1e-14", atol = "1e-14";
  std::string method = "rk87";  // --method NAME (sens/integrator/methods.hpp)
  std::string max_steps;
  int order = 1;
  bool progress = false;
  std::vector<std::string> params, options;
  std::string wrt;    // --wrt NAME[,NAME...]
  std::string times;  // --times t1,t2,... (absolute times, as t0 and tf)
};

// Adds the problem flags to a subcommand (`--order 0` only where allow_order0).
void add_problem_options(CLI::App& cmd, ProblemArgs& args, bool allow_order0);

// Adds a hidden flag that belongs to another subcommand, so that giving it here is an Error
// saying where it belongs ("--tolerance is an option of `sens validate`") instead of a generic
// parse error; refuse_foreign_options() throws it after parsing.
struct ForeignOption {
  std::string name, owner, hint;
  CLI::Option* option = nullptr;
};
void add_foreign_option(CLI::App& cmd, std::vector<ForeignOption>& list, std::string name, std::string owner,
                        std::string hint = {});
void refuse_foreign_options(const std::vector<ForeignOption>& list, const std::string& command);

// Builds the Problem: the model's parameters from their defaults and --param, x0 from --state or
// --elements (which needs a cartesian_mu model), tf = t0 + tof (a nonzero tof below the resolution
// of t0 is refused), the tolerances, the integration method (--method), --max-steps and the
// backend options.
Problem build_problem(const Dynamics& dynamics, const ProblemArgs& args);

}  // namespace sens::cli
