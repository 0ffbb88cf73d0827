// sens CLI: `sens list [--json]`, the plugins on the search path.
//
// For each model: name, dimensions, parameters with their defaults (shortest form that reads
// back exactly) and units; for each backend: orders, exactness, options. Then the plugins that
// another file of the same kind and name shadows (with the file that wins), and every file or
// folder that could not be read, with the reason. Text from plugins is escaped (terminal_text.hpp).
// --json prints one object with the keys models, backends, shadowed, problems.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <sens/plugin/registry.hpp>

namespace sens::cli {

struct ListCommand;

std::shared_ptr<ListCommand> add_list_command(CLI::App& app);
bool list_command_selected(const ListCommand& cmd);
int run_list_command(const sens::Registry& registry, const ListCommand& cmd);

}  // namespace sens::cli
