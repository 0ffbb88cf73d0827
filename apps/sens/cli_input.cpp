#include "cli_input.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sens/elements.hpp>
#include <sens/error.hpp>
#include <sens/integrator/methods.hpp>
#include <sens/parse.hpp>

namespace sens::cli {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

[[noreturn]] void refuse(const std::string& message) { throw Error(ErrorKind::invalid_input, message); }

// A positive integer (--max-steps).
long parse_count(const std::string& raw, const std::string& what) {
  return ::sens::parse_integer(raw, what, 1, std::numeric_limits<long>::max());
}

}  // namespace

double parse_number(const std::string& raw, const std::string& what) { return ::sens::parse_real(raw, what); }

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
  if (eq == std::string::npos || trim(text.substr(0, eq)).empty()) {
    refuse(fmt::format("{}: expected KEY=VALUE, but '{}' was given", what, text));
  }
  return {trim(text.substr(0, eq)), trim(text.substr(eq + 1))};
}

std::map<std::string, std::string> parse_key_values(const std::vector<std::string>& items, const std::string& what) {
  std::map<std::string, std::string> out;
  for (const auto& item : items) {
    auto [key, value] = parse_key_value(item, what);
    if (out.count(key)) {
      refuse(fmt::format("{}: '{}' is given twice ({}={} and {}={}); give each key once", what, key, key, out[key], key,
                         value));
    }
    out.emplace(std::move(key), std::move(value));
  }
  return out;
}

void add_problem_options(CLI::App& cmd, ProblemArgs& a, bool allow_order0) {
  cmd.add_option("--state", a.state, "initial state x1,...,xn");
  cmd.add_option("--elements", a.elements,
                 "initial orbital elements a=..,e=..,i=..,raan=..,argp=..,nu=.. (angles in degrees)");
  cmd.add_option("--control", a.control, "controls u1,...,um held constant over the propagation");
  cmd.add_option("--tof", a.tof, "time of flight in the model's time unit (negative: backwards)")->required();
  cmd.add_option("--t0", a.t0, "initial time (default 0)");
  cmd.add_option("--order", a.order,
                 allow_order0 ? "0: state, 1: + STM, 2: + STT (default 1)" : "1: STM, 2: + STT (default 1)")
      ->check(CLI::Range(allow_order0 ? 0 : 1, 2));
  cmd.add_option("--rtol", a.rtol, "relative tolerance (default 1e-14)");
  cmd.add_option("--atol", a.atol, "absolute tolerance (default 1e-14)");
  cmd.add_option("--method", a.method,
                 fmt::format("integration method: {} (default rk87, Prince-Dormand RK8(7)13M; verner98: Verner's "
                             "9(8) pair)",
                             method_names_text()));
  cmd.add_option("--max-steps", a.max_steps, "limit on accepted + rejected steps (default 50000000)");
  cmd.add_option("--param", a.params, "model parameter NAME=VALUE (repeatable)");
  cmd.add_option("--option", a.options, "backend option KEY=VALUE (repeatable)");
  cmd.add_option("--wrt", a.wrt, "parameters NAME[,NAME...] to differentiate with respect to (dxf_dp, d2xf_dz2)");
  cmd.add_option("--times", a.times,
                 "output times t1,t2,... between t0 and t0 + tof, in that direction: the state and its derivatives "
                 "there from the same run (JSON key outputs)");
  cmd.add_flag("--progress", a.progress,
               "show the progress on standard error (default: when it is a terminal and the run lasts over a second)");
}

void add_foreign_option(CLI::App& cmd, std::vector<ForeignOption>& list, std::string name, std::string owner,
                        std::string hint) {
  CLI::Option* o = cmd.add_option(name)->group("");  // hidden from --help
  list.push_back({std::move(name), std::move(owner), std::move(hint), o});
}

void refuse_foreign_options(const std::vector<ForeignOption>& list, const std::string& command) {
  for (const auto& f : list) {
    if (f.option->count() > 0) {
      refuse(fmt::format("{} is an option of `sens {}`, not of `sens {}`{}", f.name, f.owner, command,
                         f.hint.empty() ? "" : "; " + f.hint));
    }
  }
}

Problem build_problem(const Dynamics& d, const ProblemArgs& a) {
  Problem p;
  p.params = default_parameters(d);
  for (const auto& [key, value] : parse_key_values(a.params, "--param")) {
    set_parameter(p, d, key, parse_number(value, fmt::format("--param {}", key)));
  }
  const double tof = parse_number(a.tof, "--tof");
  const double t0 = parse_number(a.t0, "--t0");
  p.order = a.order;
  p.t0 = t0;
  p.tf = t0 + tof;
  if (!std::isfinite(p.tf)) {
    refuse(fmt::format("--t0 {} plus --tof {} overflows ({})", a.t0, a.tof, p.tf));
  }
  if (tof != 0.0 && p.tf == t0) {
    refuse(
        fmt::format("--tof {} is below the resolution of --t0 {}: t0 + tof == t0 in double precision (the doubles "
                    "near t0 are {} apart); shift the time origin or lengthen the time of flight",
                    a.tof, a.t0, std::nextafter(std::abs(t0), INFINITY) - std::abs(t0)));
  }
  p.integrator.rtol = parse_number(a.rtol, "--rtol");
  p.integrator.atol = parse_number(a.atol, "--atol");
  if (const auto m = method_from_string(a.method)) {
    p.integrator.method = *m;
  } else {
    refuse(fmt::format("--method: unknown integration method '{}'; the methods are {}", a.method, method_names_text()));
  }
  if (!a.max_steps.empty()) p.integrator.max_steps = parse_count(a.max_steps, "--max-steps");
  p.options = parse_key_values(a.options, "--option");
  if (!a.state.empty() && !a.elements.empty()) refuse("give either --state or --elements, not both");
  if (!a.state.empty()) {
    p.x0 = parse_list(a.state, "--state");
  } else if (!a.elements.empty()) {
    if (d.layout() != StateLayout::cartesian_mu) {
      refuse(
          fmt::format("--elements needs a model whose state is Cartesian position and velocity about a body with "
                      "parameter mu; model '{}' is not; use --state",
                      d.name()));
    }
    std::vector<std::string> items;
    for (std::size_t start = 0;;) {
      const auto comma = a.elements.find(',', start);
      items.push_back(a.elements.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    static const char* known[] = {"a", "e", "i", "raan", "argp", "nu"};
    std::map<std::string, double> el;
    for (const auto& [key, value] : parse_key_values(items, "--elements")) {
      if (std::find(std::begin(known), std::end(known), key) == std::end(known)) {
        refuse(
            fmt::format("--elements: unknown element '{}'; expected a, e, i, raan, argp, nu (angles in degrees)", key));
      }
      el[key] = parse_number(value, fmt::format("--elements {}", key));
    }
    for (const char* k : known) {
      if (!el.count(k))
        refuse(fmt::format("--elements: element '{}' is missing; give all of a, e, i, raan, argp, nu", k));
    }
    const double mu = p.params[static_cast<std::size_t>(parameter_index(d, "mu"))];
    const double deg = std::numbers::pi / 180.0;
    const OrbitalElements oe{el["a"], el["e"], el["i"] * deg, el["raan"] * deg, el["argp"] * deg, el["nu"] * deg};
    const auto x = elements_to_cartesian(oe, mu);
    p.x0.assign(x.begin(), x.end());
  } else {
    refuse("an initial state is required: give --state x1,...,xn or --elements a=..,e=..,i=..,raan=..,argp=..,nu=..");
  }
  if (!a.control.empty()) p.u = parse_list(a.control, "--control");
  if (!a.wrt.empty()) {
    std::size_t start = 0;
    while (true) {
      const auto comma = a.wrt.find(',', start);
      const std::string name =
          trim(a.wrt.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (name.empty()) refuse(fmt::format("--wrt: empty parameter name in '{}'", a.wrt));
      (void)parameter_index(d, name);  // names the model's parameters when unknown
      p.wrt.push_back(name);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  if (!a.times.empty()) p.times = parse_list(a.times, "--times");
  return p;
}

}  // namespace sens::cli
