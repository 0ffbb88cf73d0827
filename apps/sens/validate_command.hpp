// sens CLI: `sens validate`, several backends on one problem, compared with a reference.
//
//   sens validate --model M --backends B1,B2[,...]|all [--order 1|2] <the problem flags of
//                 propagate> [--tolerance T] [--json PATH|-]
//
// The comparison is sens::validate_backends (sens/validation.hpp); this file only loads the
// backends and formats the report as a table (standard output) and as JSON. `all`: every backend
// on the search path, `variational` first; one that cannot run here is "unavailable", one that
// fails to load or throws is "failed: <message>", and the others still run.
// Exit status: 0 when every row passes, 2 when an exact backend differs by more than the
// tolerance or a backend failed (or, in an explicit list, could not run), 1 on bad input.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <sens/plugin/registry.hpp>

namespace sens::cli {

struct ValidateCommand;

std::shared_ptr<ValidateCommand> add_validate_command(CLI::App& app);
bool validate_command_selected(const ValidateCommand& cmd);
int run_validate_command(const sens::Registry& registry, const ValidateCommand& cmd);

}  // namespace sens::cli
