#include "ocp_json.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sens/error.hpp>
#include <sstream>

namespace sens::cli {

namespace {

using nlohmann::json;

json rows(const std::vector<double>& v, int n_rows, int dim) {
  json a = json::array();
  for (int i = 0; i < n_rows; ++i) a.push_back(std::vector<double>(v.begin() + i * dim, v.begin() + (i + 1) * dim));
  return a;
}

const char* type_words(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::binary:
      return "binary data";
    default:
      return "a number";
  }
}

// Reads one warm-start file, naming the file and the key in every error.
class Reader {
 public:
  explicit Reader(std::string file) : m_file(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error(ErrorKind::invalid_input, fmt::format("--warm-start '{}': key '{}': {}", m_file, key, what));
  }

  const json& at(const json& obj, const std::string& key, const std::string& path) const {
    if (!obj.contains(key)) fail(path, "missing");
    return obj.at(key);
  }

  double number(const json& v, const std::string& key) const {
    if (!v.is_number()) fail(key, fmt::format("expected a number, but {} was given", type_words(v)));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key, fmt::format("expected a finite number, but {} was given", d));
    return d;
  }

  std::vector<double> numbers(const json& a, const std::string& key, std::size_t size) const {
    if (!a.is_array()) fail(key, fmt::format("expected an array, but {} was given", type_words(a)));
    if (a.size() != size) fail(key, fmt::format("expected {} values, but {} were given", size, a.size()));
    std::vector<double> out;
    out.reserve(size);
    for (std::size_t i = 0; i < size; ++i) out.push_back(number(a[i], fmt::format("{}[{}]", key, i)));
    return out;
  }

  // `count` rows of `dim` numbers, flattened.
  std::vector<double> table(const json& a, const std::string& key, std::size_t count, std::size_t dim) const {
    if (!a.is_array()) fail(key, fmt::format("expected an array of rows, but {} was given", type_words(a)));
    if (a.size() != count) fail(key, fmt::format("expected {} rows, but {} were given", count, a.size()));
    std::vector<double> out;
    out.reserve(count * dim);
    for (std::size_t i = 0; i < count; ++i) {
      const auto row = numbers(a[i], fmt::format("{}[{}]", key, i), dim);
      out.insert(out.end(), row.begin(), row.end());
    }
    return out;
  }

  // Strictly increasing: a repeated or reversed time makes the interpolation (and IPOPT) fail.
  void increasing(const std::vector<double>& v, const std::string& key) const {
    for (std::size_t i = 1; i < v.size(); ++i) {
      if (!(v[i] > v[i - 1])) {
        fail(key, fmt::format("the values must increase strictly, but {}[{}] = {} follows {}[{}] = {}", key, i, v[i],
                              key, i - 1, v[i - 1]));
      }
    }
  }

  int nodes(const json& v) const {
    constexpr double max_nodes = 2147483646.0;
    if (!v.is_number()) fail("nodes", fmt::format("expected a whole number, but {} was given", type_words(v)));
    const double d = v.get<double>();
    if (!(d >= 1.0 && d <= max_nodes) || d != std::floor(d) ||
        (v.is_number_integer() && (v.get<long long>() < 1 || v.get<long long>() > 2147483646LL))) {
      fail("nodes", fmt::format("expected a whole number in [1, {}], but {} was given", max_nodes, v.dump()));
    }
    return static_cast<int>(d);
  }

 private:
  std::string m_file;
};

}  // namespace

json solution_json(const OcpRun& run, const ocp::OcpProblem& problem, const ocp::OcpSolution& sol,
                   const ocp::Discrepancy& disc) {
  const int n = sol.nodes, ns = sol.state_dim, nc = sol.control_dim;
  return {{"problem", run.problem},
          {"heating_limit", run.problem == "shuttle" ? json(run.heating_limit) : json(nullptr)},
          {"nodes", n},
          {"jacobian", sol.jacobian},
          {"hessian", sol.hessian},
          {"objective", sol.objective},
          {"objective_name", problem.report_name},
          {"cost", sol.cost},
          {"tf", sol.tf},
          {"iterations", sol.iterations},
          {"cpu_seconds", sol.cpu_seconds},
          {"wall_seconds", sol.wall_seconds},
          {"status", sol.status},
          {"converged", sol.converged},
          {"discrepancy",
           {{"state", problem.state_names.empty() ? std::string("x0") : problem.state_names[0]},
            {"mean", disc.mean.empty() ? 0.0 : disc.mean[0]},
            {"max", disc.max.empty() ? 0.0 : disc.max[0]},
            {"mean_per_state", disc.mean},
            {"max_per_state", disc.max}}},
          {"state_names", problem.state_names},
          {"control_names", problem.control_names},
          {"tau", sol.tau},
          {"t", sol.t},
          {"states", rows(sol.states, n + 1, ns)},
          {"controls", rows(sol.controls, n + 1, nc)},
          {"costates", rows(sol.costates, n + 1, ns)},
          {"multipliers",
           {{"path", rows(sol.path_multipliers, n, static_cast<int>(problem.path.size()))},
            {"state_lower", rows(sol.state_bound_lo, n + 1, ns)},
            {"state_upper", rows(sol.state_bound_hi, n + 1, ns)},
            {"control_lower", rows(sol.control_bound_lo, n + 1, nc)},
            {"control_upper", rows(sol.control_bound_hi, n + 1, nc)},
            {"tf_lower", sol.tf_bound_lo},
            {"tf_upper", sol.tf_bound_hi}}}};
}

ocp::OcpSolution read_warm_start(const std::string& file, const OcpRun& run, const ocp::OcpProblem& problem) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw Error(ErrorKind::not_found, fmt::format("--warm-start: cannot read '{}': {}", file, std::strerror(err)));
  }
  json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw Error(ErrorKind::invalid_input, fmt::format("--warm-start '{}': not valid JSON ({})", file, e.what()));
  }
  if (!j.is_object()) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("--warm-start '{}': expected a JSON object (what --json writes), but {} was given", file,
                            type_words(j)));
  }
  const Reader r(file);
  if (j.contains("problem")) {
    const json& p = j.at("problem");
    if (!p.is_string()) r.fail("problem", fmt::format("expected a string, but {} was given", type_words(p)));
    if (p.get<std::string>() != run.problem) {
      r.fail("problem", fmt::format("the file holds a solution of '{}', but this is a '{}' solve", p.get<std::string>(),
                                    run.problem));
    }
  }
  ocp::OcpSolution s;
  s.problem = run.problem;
  s.nodes = r.nodes(r.at(j, "nodes", "nodes"));
  s.state_dim = problem.dynamics->state_dim();
  s.control_dim = problem.dynamics->control_dim();
  const auto n = static_cast<std::size_t>(s.nodes);
  const auto ns = static_cast<std::size_t>(s.state_dim), nc = static_cast<std::size_t>(s.control_dim);
  s.t = r.numbers(r.at(j, "t", "t"), "t", n + 1);
  r.increasing(s.t, "t");
  s.t0 = s.t.front();
  s.tf = s.t.back();
  if (j.contains("tau")) {
    s.tau = r.numbers(j.at("tau"), "tau", n + 1);
    r.increasing(s.tau, "tau");
  } else {
    for (double t : s.t) s.tau.push_back(2.0 * (t - s.t0) / (s.tf - s.t0) - 1.0);
  }
  s.states = r.table(r.at(j, "states", "states"), "states", n + 1, ns);
  s.controls = r.table(r.at(j, "controls", "controls"), "controls", n + 1, nc);
  // Multipliers (optional; a file without them gives a primal warm start).
  if (j.contains("costates") && j.contains("multipliers")) {
    const json& m = j.at("multipliers");
    if (!m.is_object()) r.fail("multipliers", fmt::format("expected an object, but {} was given", type_words(m)));
    const std::size_t ng = problem.path.size();
    s.costates = r.table(j.at("costates"), "costates", n + 1, ns);
    if (ng > 0) s.path_multipliers = r.table(r.at(m, "path", "multipliers.path"), "multipliers.path", n, ng);
    s.state_bound_lo = r.table(r.at(m, "state_lower", "multipliers.state_lower"), "multipliers.state_lower", n + 1, ns);
    s.state_bound_hi = r.table(r.at(m, "state_upper", "multipliers.state_upper"), "multipliers.state_upper", n + 1, ns);
    s.control_bound_lo =
        r.table(r.at(m, "control_lower", "multipliers.control_lower"), "multipliers.control_lower", n + 1, nc);
    s.control_bound_hi =
        r.table(r.at(m, "control_upper", "multipliers.control_upper"), "multipliers.control_upper", n + 1, nc);
    if (m.contains("tf_lower")) s.tf_bound_lo = r.number(m.at("tf_lower"), "multipliers.tf_lower");
    if (m.contains("tf_upper")) s.tf_bound_hi = r.number(m.at("tf_upper"), "multipliers.tf_upper");
    if (j.contains("converged")) {
      if (!j.at("converged").is_boolean())
        r.fail("converged", fmt::format("expected true or false, but {} was given", type_words(j.at("converged"))));
      s.converged = j.at("converged").get<bool>();
    }
  }
  s.build_interpolants();
  return s;
}

}  // namespace sens::cli
