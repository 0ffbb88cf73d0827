// sens CLI: `sens propagate`, one problem with one backend.
//
//   sens propagate --model M --backend B [--order 0|1|2] (--state ... | --elements ...) --tof T
//                  [--t0 T0] [--rtol R] [--atol A] [--max-steps N] [--control ...] [--param K=V]...
//                  [--option K=V]... [--progress] [--json PATH|-]
//   sens propagate ... --batch FILE [--threads N]
//
// Prints a summary (or, with --json -, the JSON alone) on standard output; --json PATH writes the
// result object of result_format.hpp through OutputSet. The output path is checked before the
// propagation, which stops cleanly on Ctrl-C or SIGTERM (run_control.hpp). An order the backend
// does not compute is an error that lists the backends that do.
//
// --batch FILE (batch_input.hpp) propagates every row of FILE with sens::propagate_batch over N
// CPU threads (default: the cores) and writes one object: the shared inputs and `results`, one
// result object per row in file order. Exit status: 0 when every row succeeded, 2 when some row
// failed numerically (written all the same, with its status and message), 1 for an error (a
// malformed file, refused before any work: nothing written).
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <sens/plugin/registry.hpp>

namespace sens::cli {

struct PropagateCommand;

std::shared_ptr<PropagateCommand> add_propagate_command(CLI::App& app);
bool propagate_command_selected(const PropagateCommand& cmd);
int run_propagate_command(const sens::Registry& registry, const PropagateCommand& cmd);

}  // namespace sens::cli
