#include "ocp_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sens/error.hpp>
#include <sens/ocp/problems.hpp>
#include <sens/ocp/solver.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_output.hpp"

namespace sens::cli {

struct OcpCommand {
  CLI::App* ocp = nullptr;
  CLI::App* solve = nullptr;
  std::string problem;
  std::string heating_limit = "on";
  int nodes = 0;
  std::string jacobian = "dual";
  std::string hessian = "exact";
  std::string warm_start;
  std::string warm_start_multipliers = "on";
  std::vector<std::string> ipopt;
  std::string json;
  std::string plots;
};

std::shared_ptr<OcpCommand> add_ocp_command(CLI::App& app) {
  auto cmd = std::make_shared<OcpCommand>();
  cmd->ocp = app.add_subcommand("ocp", "optimal control: flipped Radau pseudospectral transcription solved with IPOPT");
  cmd->ocp->require_subcommand(1);
  auto* s = cmd->ocp->add_subcommand("solve", "solve one optimal control problem");
  cmd->solve = s;
  s->add_option("--problem", cmd->problem, "shuttle | orbit_raising")->required();
  s->add_option("--heating-limit", cmd->heating_limit,
                "shuttle only: the q <= 70 BTU/ft^2/s path constraint, on | off (default on)");
  s->add_option("--nodes", cmd->nodes, "number of collocation nodes (>= 3)")->required();
  s->add_option("--jacobian", cmd->jacobian, "dual | cd3 | cd5 | cd7 | complex-step (default dual)");
  s->add_option("--hessian", cmd->hessian, "exact (hyper-dual numbers) | lbfgs (IPOPT's quasi-Newton) (default exact)");
  s->add_option("--warm-start", cmd->warm_start, "start from a solution written by --json (any node count)");
  s->add_option("--warm-start-multipliers", cmd->warm_start_multipliers,
                "with --warm-start: also interpolate the file's multipliers and start IPOPT primal-dual, on | off "
                "(default on; off: the primal point only)");
  s->add_option("--ipopt", cmd->ipopt, "IPOPT option KEY=VALUE (repeatable), e.g. print_level=5");
  s->add_option("--json", cmd->json, "write the solution as JSON to PATH, or - for standard output");
  s->add_option("--plots", cmd->plots,
                "write PNG plots (gnuplot) of states, controls, ground track and discrepancy to DIR");
  return cmd;
}

bool ocp_command_selected(const OcpCommand& cmd) { return cmd.solve != nullptr && cmd.solve->parsed(); }

namespace {

using nlohmann::json;

json rows(const std::vector<double>& v, int n_rows, int dim) {
  json a = json::array();
  for (int i = 0; i < n_rows; ++i) a.push_back(std::vector<double>(v.begin() + i * dim, v.begin() + (i + 1) * dim));
  return a;
}

std::vector<double> flatten(const json& a, int dim, const std::string& key, const std::string& file) {
  std::vector<double> out;
  if (!a.is_array()) throw Error(ErrorKind::invalid_input, "--warm-start " + file + ": '" + key + "' is not an array");
  for (const auto& r : a) {
    if (!r.is_array() || static_cast<int>(r.size()) != dim) {
      throw Error(ErrorKind::invalid_input,
                  fmt::format("--warm-start {}: every row of '{}' must hold {} values", file, key, dim));
    }
    for (const auto& x : r) out.push_back(x.get<double>());
  }
  return out;
}

ocp::OcpSolution read_solution(const std::string& file, const ocp::OcpProblem& problem) {
  std::ifstream in(file);
  if (!in) throw Error(ErrorKind::not_found, "--warm-start: cannot read '" + file + "'");
  json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw Error(ErrorKind::invalid_input, "--warm-start " + file + ": not valid JSON (" + e.what() + ")");
  }
  for (const char* key : {"nodes", "t", "states", "controls"})
    if (!j.contains(key))
      throw Error(ErrorKind::invalid_input, std::string("--warm-start ") + file + ": missing key '" + key + "'");
  ocp::OcpSolution s;
  s.problem = j.value("problem", std::string());
  s.nodes = j.at("nodes").get<int>();
  s.state_dim = problem.dynamics->state_dim();
  s.control_dim = problem.dynamics->control_dim();
  s.t = j.at("t").get<std::vector<double>>();
  if (s.nodes < 1 || static_cast<int>(s.t.size()) != s.nodes + 1) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("--warm-start {}: 't' must hold nodes + 1 = {} times", file, s.nodes + 1));
  }
  s.t0 = s.t.front();
  s.tf = s.t.back();
  if (j.contains("tau")) {
    s.tau = j.at("tau").get<std::vector<double>>();
  } else {
    for (double t : s.t) s.tau.push_back(2.0 * (t - s.t0) / (s.tf - s.t0) - 1.0);
  }
  s.states = flatten(j.at("states"), s.state_dim, "states", file);
  s.controls = flatten(j.at("controls"), s.control_dim, "controls", file);
  // Multipliers (optional; a file without them gives a primal warm start).
  if (j.contains("costates") && j.contains("multipliers")) {
    const json& m = j.at("multipliers");
    const int ng = static_cast<int>(problem.path.size());
    s.costates = flatten(j.at("costates"), s.state_dim, "costates", file);
    if (ng > 0) s.path_multipliers = flatten(m.at("path"), ng, "multipliers.path", file);
    s.state_bound_lo = flatten(m.at("state_lower"), s.state_dim, "multipliers.state_lower", file);
    s.state_bound_hi = flatten(m.at("state_upper"), s.state_dim, "multipliers.state_upper", file);
    s.control_bound_lo = flatten(m.at("control_lower"), s.control_dim, "multipliers.control_lower", file);
    s.control_bound_hi = flatten(m.at("control_upper"), s.control_dim, "multipliers.control_upper", file);
    s.tf_bound_lo = m.value("tf_lower", 0.0);
    s.tf_bound_hi = m.value("tf_upper", 0.0);
    s.converged = j.value("converged", false);
    if (!s.has_multipliers(ng)) {
      throw Error(ErrorKind::invalid_input, "--warm-start " + file + ": the multipliers do not match 'nodes'");
    }
  }
  s.build_interpolants();
  return s;
}

void write_plots(const std::string& dir, const std::string& problem_name, const ocp::OcpProblem& p,
                 const ocp::OcpSolution& s, const ocp::Discrepancy& d) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(ErrorKind::invalid_input, "--plots: cannot create '" + dir + "': " + ec.message());
  const int n = s.nodes, ns = s.state_dim, nc = s.control_dim;
  auto path = [&](const std::string& f) { return (fs::path(dir) / f).string(); };
  {
    std::ofstream f(path("nodes.dat"));
    f.precision(17);
    f << "# t states(" << ns << ") controls(" << nc << ") |propagated - optimised|(" << ns << ")\n";
    for (int i = 0; i <= n; ++i) {
      f << s.t[i];
      for (int k = 0; k < ns; ++k) f << ' ' << s.states[i * ns + k];
      for (int k = 0; k < nc; ++k) f << ' ' << s.controls[i * nc + k];
      for (int k = 0; k < ns; ++k) f << ' ' << std::fabs(d.propagated[i * ns + k] - s.states[i * ns + k]);
      f << '\n';
    }
  }
  {
    std::ofstream f(path("interpolant.dat"));
    f.precision(17);
    std::vector<double> x(ns), u(std::max(nc, 1));
    const int m = 10 * n;
    for (int k = 0; k <= m; ++k) {
      const double t = s.t0 + (s.tf - s.t0) * k / m;
      s.state_at(t, x.data());
      s.control_at(t, u.data());
      f << t;
      for (double v : x) f << ' ' << v;
      for (int c = 0; c < nc; ++c) f << ' ' << u[c];
      f << '\n';
    }
  }
  auto name = [](const std::vector<std::string>& names, int k, const char* fallback) {
    return k < static_cast<int>(names.size()) ? names[k] : fmt::format("{}{}", fallback, k);
  };
  std::ostringstream g;
  g << "set terminal pngcairo size 1400,900 noenhanced\nset grid\nset key off\n";
  const int cols = ns > 4 ? 3 : 2;
  g << "set output '" << path("states.png") << "'\nset multiplot layout " << (ns + cols - 1) / cols << "," << cols
    << " title '" << problem_name << ": states (points: nodes, lines: interpolant)'\n";
  for (int k = 0; k < ns; ++k)
    g << "set title '" << name(p.state_names, k, "x") << "'\nplot '" << path("interpolant.dat") << "' u 1:" << 2 + k
      << " w l lw 2, '" << path("nodes.dat") << "' u 1:" << 2 + k << " w p pt 7 ps 0.6\n";
  g << "unset multiplot\n";
  g << "set output '" << path("controls.png") << "'\nset multiplot layout 1," << nc << " title '" << problem_name
    << ": controls'\n";
  for (int c = 0; c < nc; ++c)
    g << "set title '" << name(p.control_names, c, "u") << "'\nplot '" << path("interpolant.dat")
      << "' u 1:" << 2 + ns + c << " w l lw 2, '" << path("nodes.dat") << "' u 1:" << 2 + ns + c
      << " w p pt 7 ps 0.6\n";
  g << "unset multiplot\n";
  g << "set output '" << path("discrepancy.png") << "'\nset multiplot layout " << (ns + cols - 1) / cols << "," << cols
    << " title '" << problem_name << ": |propagated - optimised| at the nodes (RK8(7)13M)'\n";
  for (int k = 0; k < ns; ++k)
    g << "set title '" << name(p.state_names, k, "x") << "'\nplot '" << path("nodes.dat") << "' u 1:" << 2 + ns + nc + k
      << " w lp pt 7 ps 0.5\n";
  g << "unset multiplot\n";
  if (ns == 6) {  // the shuttle: longitude / latitude in degrees
    g << "set output '" << path("ground_track.png") << "'\nset title '" << problem_name
      << ": ground track'\nset xlabel 'longitude [deg]'\nset ylabel 'latitude [deg]'\nplot '" << path("interpolant.dat")
      << "' u ($3*180/pi):($4*180/pi) w l lw 2\n";
  } else {  // orbit raising: the spiral in the orbital plane
    g << "set output '" << path("ground_track.png") << "'\nset title '" << problem_name
      << ": trajectory'\nset size ratio -1\nset xlabel 'x'\nset ylabel 'y'\nplot '" << path("interpolant.dat")
      << "' u ($2*cos($3)):($2*sin($3)) w l lw 2\n";
  }
  const std::string script = path("plots.gp");
  std::ofstream(script) << g.str();
  const std::string command = "gnuplot '" + script + "' 2>&1";
  if (std::system(command.c_str()) != 0) {
    throw Error(ErrorKind::unsupported,
                "--plots: gnuplot failed (is it installed?); the data and script are in " + dir);
  }
}

}  // namespace

int run_ocp_command(const sens::Registry& registry, const OcpCommand& cmd) {
  if (cmd.problem != "shuttle" && cmd.problem != "orbit_raising") {
    throw Error(ErrorKind::invalid_input,
                "--problem: unknown problem '" + cmd.problem + "'; accepted: shuttle, orbit_raising");
  }
  if (cmd.nodes < 3) {
    throw Error(ErrorKind::invalid_input, fmt::format("--nodes must be >= 3, but a value of {} was given", cmd.nodes));
  }
  if (cmd.heating_limit != "on" && cmd.heating_limit != "off") {
    throw Error(ErrorKind::invalid_input,
                "--heating-limit: '" + cmd.heating_limit + "' is not accepted; accepted: on, off");
  }
  if (cmd.warm_start_multipliers != "on" && cmd.warm_start_multipliers != "off") {
    throw Error(ErrorKind::invalid_input,
                "--warm-start-multipliers: '" + cmd.warm_start_multipliers + "' is not accepted; accepted: on, off");
  }
  ocp::SolveOptions opt;
  opt.warm_start_multipliers = cmd.warm_start_multipliers == "on";
  opt.jacobian = ocp::parse_jacobian_scheme(cmd.jacobian);
  opt.hessian = ocp::parse_hessian_mode(cmd.hessian);
  for (const auto& kv : cmd.ipopt) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw Error(ErrorKind::invalid_input, "--ipopt '" + kv + "': expected KEY=VALUE, e.g. print_level=5");
    }
    opt.ipopt.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  const bool heating = cmd.heating_limit == "on";
  const ocp::OcpProblem problem = ocp::make_problem(registry, cmd.problem, heating);
  ocp::OcpSolution coarse;
  if (!cmd.warm_start.empty()) {
    coarse = read_solution(cmd.warm_start, problem);
    opt.warm_start = &coarse;
  }
  ocp::retain_freed_memory();  // MUMPS re-allocates its workspace at every factorisation (solver.hpp)
  const ocp::OcpSolution sol = ocp::solve(problem, cmd.nodes, opt);
  const int n = sol.nodes, ns = sol.state_dim, nc = sol.control_dim;
  ocp::Discrepancy disc;
  if (!sol.states.empty()) disc = ocp::discrepancy(problem, sol);

  const std::string label =
      cmd.problem == "shuttle" ? fmt::format("shuttle (heating limit {})", cmd.heating_limit) : cmd.problem;
  if (!cmd.json.empty() && !sol.states.empty()) {
    json j = {{"problem", cmd.problem},
              {"heating_limit", cmd.problem == "shuttle" ? json(heating) : json(nullptr)},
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
    write_output(cmd.json, j.dump(1) + "\n");
  }
  std::ostream& out = cmd.json == "-" ? std::cerr : std::cout;
  out << fmt::format("problem      {}, {} nodes, jacobian {}, hessian {}{}\n", label, n, sol.jacobian, sol.hessian,
                     cmd.warm_start.empty() ? "" : ", warm start from " + cmd.warm_start);
  out << fmt::format("status       {}\n", sol.status);
  if (!sol.states.empty()) {
    out << fmt::format("objective    {:.10f}  ({})\n", sol.objective, problem.report_name);
    out << fmt::format("final time   {:.6f}\n", sol.tf);
  }
  out << fmt::format("iterations   {}\n", sol.iterations);
  out << fmt::format("cpu seconds  {:.3f}  (wall {:.3f})\n", sol.cpu_seconds, sol.wall_seconds);
  if (!disc.max.empty()) {
    out << fmt::format(
        "discrepancy  {}: mean {:.4e}  max {:.4e}  (RK8(7)13M propagation of the interpolated controls)\n",
        problem.state_names.empty() ? "x0" : problem.state_names[0], disc.mean[0], disc.max[0]);
    if (!disc.ok) out << "             " << disc.message << "\n";
  }
  if (!cmd.plots.empty() && !sol.states.empty()) {
    write_plots(cmd.plots, label, problem, sol, disc);
    out << "plots        " << cmd.plots << "/{states,controls,ground_track,discrepancy}.png\n";
  }
  if (!sol.converged) {
    std::cerr << "sens: ocp solve did not converge: IPOPT: " << sol.status << "\n";
    return 3;
  }
  return 0;
}

}  // namespace sens::cli
