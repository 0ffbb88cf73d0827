#include "ocp_command.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sens/error.hpp>
#include <sens/ocp/problems.hpp>
#include <sens/ocp/solver.hpp>
#include <string>
#include <vector>

#include "gnuplot.hpp"
#include "ocp_json.hpp"
#include "ocp_plots.hpp"
#include "output_file.hpp"
#include "result_format.hpp"
#include "run_control.hpp"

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
                "write PNG plots (gnuplot) of states, controls, outputs, ground track and discrepancy to DIR");
  return cmd;
}

bool ocp_command_selected(const OcpCommand& cmd) { return cmd.solve != nullptr && cmd.solve->parsed(); }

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
  std::vector<std::string> seen;
  for (const auto& kv : cmd.ipopt) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw Error(ErrorKind::invalid_input, "--ipopt '" + kv + "': expected KEY=VALUE, e.g. print_level=5");
    }
    const std::string key = kv.substr(0, eq);
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      throw Error(ErrorKind::invalid_input, "--ipopt: '" + key + "' is given twice; give each key once");
    seen.push_back(key);
    opt.ipopt.emplace_back(key, kv.substr(eq + 1));
  }
  const OcpRun run{cmd.problem, cmd.heating_limit == "on"};
  const std::string model = cmd.problem == "shuttle" ? "shuttle_reentry" : "orbit_raising";

  // The outputs, checked before any work; the model plugin and the warm-start file are inputs.
  std::vector<std::filesystem::path> inputs = {registry.resolve(PluginKind::model, model)};
  if (!cmd.warm_start.empty()) inputs.emplace_back(cmd.warm_start);
  OutputSet out(inputs);
  const bool json = !cmd.json.empty();
  const auto json_target = json ? out.declare_file("--json", cmd.json) : 0;

  const ocp::OcpProblem problem = ocp::make_problem(registry, cmd.problem, run.heating_limit);
  ocp::check_memory(problem, cmd.nodes, opt);  // before reading anything large
  const bool plots = !cmd.plots.empty();
  const std::string gnuplot = plots ? find_gnuplot("--plots") : std::string();
  const auto plots_target = plots ? out.declare_folder("--plots", cmd.plots, plot_files(problem)) : 0;
  ocp::OcpSolution coarse;
  if (!cmd.warm_start.empty()) {
    coarse = read_warm_start(cmd.warm_start, run, problem);
    opt.warm_start = &coarse;
  }
  ocp::retain_freed_memory();  // MUMPS re-allocates its workspace at every factorisation (solver.hpp)
  // IPOPT cannot be stopped from outside: a signal during the solve ends the process at once
  // (nothing is written yet); from here on it is recorded and the command unwinds.
  const ocp::OcpSolution sol = ocp::solve(problem, cmd.nodes, opt);
  const CooperativeScope cooperative;
  const int n = sol.nodes;
  ocp::Discrepancy disc;
  if (!sol.states.empty()) disc = ocp::discrepancy(problem, sol);

  const std::string label =
      cmd.problem == "shuttle" ? fmt::format("shuttle (heating limit {})", cmd.heating_limit) : cmd.problem;
  std::string report = fmt::format("problem      {}, {} nodes, jacobian {}, hessian {}{}\n", label, n, sol.jacobian,
                                   sol.hessian, cmd.warm_start.empty() ? "" : ", warm start from " + cmd.warm_start);
  report += fmt::format("status       {}\n", sol.status);
  if (!sol.states.empty()) {
    report += fmt::format("objective    {:.10f}  ({})\n", sol.objective, problem.report_name);
    report += fmt::format("final time   {:.6f}\n", sol.tf);
  }
  report += fmt::format("iterations   {}\n", sol.iterations);
  report += fmt::format("cpu seconds  {:.3f}  (wall {:.3f})\n", sol.cpu_seconds, sol.wall_seconds);
  if (!disc.max.empty()) {
    report +=
        fmt::format("discrepancy  {}: mean {:.4e}  max {:.4e}  (RK8(7)13M propagation of the interpolated controls)\n",
                    problem.state_names.empty() ? "x0" : problem.state_names[0], disc.mean[0], disc.max[0]);
    if (!disc.ok) report += "             " + disc.message + "\n";
  }
  if (json && !sol.states.empty()) out.set_text(json_target, json_text(solution_json(run, problem, sol, disc), 1));
  if (plots && !sol.states.empty()) {
    make_plots(out, plots_target, gnuplot, label, run, problem, sol, disc);
    report += fmt::format("plots        {}/{{{}}}\n", cmd.plots, fmt::join(plot_files(problem), ","));
  }
  check_interrupted("after the solve");
  // With --json - the report goes to standard error, so that standard output is the JSON alone.
  if (cmd.json == "-") {
    std::cerr << report;
  } else {
    out.append_stdout(report);
  }
  out.commit();
  if (!sol.converged) {
    std::cerr << "sens: ocp solve did not converge: IPOPT: " << sol.status << "\n";
    return 3;
  }
  return 0;
}

}  // namespace sens::cli
