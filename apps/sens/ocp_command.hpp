// sens CLI: `sens ocp solve ...`, optimal control by the flipped Radau pseudospectral method and
// IPOPT (docs/ocp.md).
//
//   sens ocp solve --problem shuttle|orbit_raising [--heating-limit on|off] --nodes N
//                  [--jacobian dual|cd3|cd5|cd7|complex-step] [--hessian exact|lbfgs]
//                  [--warm-start FILE] [--ipopt KEY=VALUE]... [--json PATH|-] [--plots DIR]
//
// Prints the objective, final time, iterations, CPU seconds, IPOPT's status and the discrepancy
// check; --json writes the object of ocp_json.hpp, which is what --warm-start reads (every defect
// of that file named by file and key); --plots draws with gnuplot (ocp_plots.hpp). The outputs are
// checked before the solve (never an input: the model plugin, the warm-start file) and written
// together at the end (output_file.hpp); a node count whose estimated memory exceeds the machine's
// is refused before anything is allocated (ocp::check_memory). Exit status: 0 converged, 3 not
// converged (IPOPT's status in words on standard error); bad input throws sens::Error (main prints
// it and exits 1).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <sens/plugin/registry.hpp>

namespace sens::cli {

struct OcpCommand;

// Adds `ocp` (with `solve`) to app; returns an object that remembers the parsed flags.
std::shared_ptr<OcpCommand> add_ocp_command(CLI::App& app);
bool ocp_command_selected(const OcpCommand& cmd);
int run_ocp_command(const sens::Registry& registry, const OcpCommand& cmd);  // throws sens::Error on bad input

}  // namespace sens::cli
