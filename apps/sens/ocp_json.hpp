// sens CLI: an optimal-control solution as JSON (`ocp solve --json`) and back (`--warm-start`).
//
// The keys: problem, heating_limit, nodes, jacobian, hessian, objective, objective_name, cost,
// tf, iterations, cpu_seconds, wall_seconds, status, converged, discrepancy {state, mean, max,
// mean_per_state, max_per_state}, state_names, control_names, tau, t, states, controls, costates,
// multipliers {path, state_lower, state_upper, control_lower, control_upper, tf_lower, tf_upper}.
// Rows are per node (nodes + 1 of them, the path multipliers: nodes).
#pragma once

#include <nlohmann/json.hpp>
#include <sens/ocp/problem.hpp>
#include <sens/ocp/solution.hpp>
#include <string>

namespace sens::cli {

struct OcpRun {
  std::string problem;  // "shuttle" | "orbit_raising"
  bool heating_limit = true;
};

[[nodiscard]] nlohmann::json solution_json(const OcpRun& run, const ocp::OcpProblem& problem,
                                           const ocp::OcpSolution& sol, const ocp::Discrepancy& disc);

// Reads a file written by solution_json for a warm start of `problem`. Every defect is an
// Error(invalid_input) naming the file and the key: not JSON, a missing key, a value of the wrong
// type ("expected a number, but a string was given"), a node count that is not a whole number in
// [1, 2147483646], rows of the wrong length, non-finite values, times that do not increase
// strictly, or a solution of another problem.
[[nodiscard]] ocp::OcpSolution read_warm_start(const std::string& file, const OcpRun& run,
                                               const ocp::OcpProblem& problem);

}  // namespace sens::cli
