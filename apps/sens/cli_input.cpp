#include "cli_input.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <sens/elements.hpp>
#include <sens/error.hpp>

namespace sens::cli {

namespace {
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}
}  // namespace

double parse_number(const std::string& raw, const std::string& what) {
  const std::string text = trim(raw);
  if (text.empty())
    throw Error(ErrorKind::invalid_input, fmt::format("{}: expected a number, but an empty value was given", what));
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0') {
    throw Error(ErrorKind::invalid_input, fmt::format("{}: '{}' is not a number", what, raw));
  }
  if (!std::isfinite(v) || errno == ERANGE) {
    if (errno == ERANGE && std::isfinite(v)) return v;  // gradual underflow is fine
    throw Error(ErrorKind::invalid_input, fmt::format("{}: expected a finite number, but '{}' was given", what, raw));
  }
  return v;
}

std::vector<double> parse_list(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::size_t start = 0;
  int index = 0;
  while (true) {
    const auto comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    out.push_back(parse_number(part, fmt::format("{} component {}", what, index++)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::pair<std::string, std::string> parse_key_value(const std::string& text, const std::string& what) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error(ErrorKind::invalid_input, fmt::format("{}: expected KEY=VALUE, but '{}' was given", what, text));
  }
  return {trim(text.substr(0, eq)), trim(text.substr(eq + 1))};
}

Problem build_problem(const Dynamics& d, const ProblemArgs& a) {
  Problem p;
  p.params = default_parameters(d);
  for (const auto& kv : a.params) {
    const auto [key, value] = parse_key_value(kv, "--param");
    set_parameter(p, d, key, parse_number(value, fmt::format("--param {}", key)));
  }
  if (!std::isfinite(a.tof))
    throw Error(ErrorKind::invalid_input,
                fmt::format("--tof: expected a finite time of flight, but {} was given", a.tof));
  if (!std::isfinite(a.t0))
    throw Error(ErrorKind::invalid_input, fmt::format("--t0: expected a finite initial time, but {} was given", a.t0));
  p.order = a.order;
  p.t0 = a.t0;
  p.tf = a.t0 + a.tof;
  p.integrator.rtol = parse_number(a.rtol, "--rtol");
  p.integrator.atol = parse_number(a.atol, "--atol");
  if (!(p.integrator.rtol > 0))
    throw Error(ErrorKind::invalid_input, fmt::format("--rtol must be positive, but {} was given", a.rtol));
  if (!(p.integrator.atol > 0))
    throw Error(ErrorKind::invalid_input, fmt::format("--atol must be positive, but {} was given", a.atol));
  for (const auto& kv : a.options) {
    auto [key, value] = parse_key_value(kv, "--option");
    p.options[key] = value;
  }
  if (!a.state.empty() && !a.elements.empty()) {
    throw Error(ErrorKind::invalid_input, "give either --state or --elements, not both");
  }
  if (!a.state.empty()) {
    p.x0 = parse_list(a.state, "--state");
  } else if (!a.elements.empty()) {
    if (d.layout() != StateLayout::cartesian_mu) {
      throw Error(ErrorKind::invalid_input,
                  fmt::format("--elements needs a model whose state is Cartesian position and velocity about a body "
                              "with parameter mu; model '{}' is not; use --state",
                              d.name()));
    }
    std::map<std::string, double> el;
    std::size_t start = 0;
    while (start <= a.elements.size()) {
      const auto comma = a.elements.find(',', start);
      const auto item = a.elements.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      const auto [key, value] = parse_key_value(item, "--elements");
      static const char* known[] = {"a", "e", "i", "raan", "argp", "nu"};
      if (std::find(std::begin(known), std::end(known), key) == std::end(known)) {
        throw Error(
            ErrorKind::invalid_input,
            fmt::format("--elements: unknown element '{}'; expected a, e, i, raan, argp, nu (angles in degrees)", key));
      }
      el[key] = parse_number(value, fmt::format("--elements {}", key));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    for (const char* k : {"a", "e", "i", "raan", "argp", "nu"}) {
      if (!el.count(k))
        throw Error(ErrorKind::invalid_input,
                    fmt::format("--elements: element '{}' is missing; give all of a, e, i, raan, argp, nu", k));
    }
    const double mu = p.params[static_cast<std::size_t>(parameter_index(d, "mu"))];
    const double deg = std::numbers::pi / 180.0;
    const OrbitalElements oe{el["a"], el["e"], el["i"] * deg, el["raan"] * deg, el["argp"] * deg, el["nu"] * deg};
    const auto x = elements_to_cartesian(oe, mu);
    p.x0.assign(x.begin(), x.end());
  } else {
    throw Error(
        ErrorKind::invalid_input,
        "an initial state is required: give --state x1,...,xn or --elements a=..,e=..,i=..,raan=..,argp=..,nu=..");
  }
  if (!a.control.empty()) p.u = parse_list(a.control, "--control");
  return p;
}

}  // namespace sens::cli
