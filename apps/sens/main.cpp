// sens: the command-line tool. Wires the commands (one file each: list_command, propagate_command,
// validate_command, ocp_command, uncertainty_command) and turns what they throw into one line on standard error and
// the exit status: 1 for an error, 128 + the signal for an interrupted run.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <sens/error.hpp>
#include <sens/plugin/registry.hpp>
#include <sens/version.hpp>
#include <string>

#include "list_command.hpp"
#include "ocp_command.hpp"
#include "propagate_command.hpp"
#include "run_control.hpp"
#include "terminal_text.hpp"
#include "uncertainty_command.hpp"
#include "validate_command.hpp"

int main(int argc, char** argv) {
  using namespace sens::cli;
  install_interrupt_handlers();
  CLI::App app{"sens: sensitivities (STM, STT) of trajectories with interchangeable derivative backends"};
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       "sens " SENS_VERSION_STRING " (plugin ABI " + std::to_string(SENS_ABI_VERSION) + ")");
  const auto list = add_list_command(app);
  const auto propagate = add_propagate_command(app);
  const auto validate = add_validate_command(app);
  const auto ocp = add_ocp_command(app);
  const auto uncertainty = add_uncertainty_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line naming the bad flag or value (CLI11's own report adds a second line).
    std::cerr << "sens: error: " << printable(e.what()) << " (see sens --help)\n";
    return 1;
  }
  try {
    const sens::Registry registry;
    if (list_command_selected(*list)) return run_list_command(registry, *list);
    if (propagate_command_selected(*propagate)) return run_propagate_command(registry, *propagate);
    if (validate_command_selected(*validate)) return run_validate_command(registry, *validate);
    if (ocp_command_selected(*ocp)) return run_ocp_command(registry, *ocp);
    if (uncertainty_command_selected(*uncertainty)) return run_uncertainty_command(registry, *uncertainty);
  } catch (const Interrupted& i) {
    std::cerr << "sens: interrupted by " << signal_name(i.signal) << (i.where.empty() ? "" : " " + i.where)
              << "; nothing was written\n";
    return 128 + i.signal;
  } catch (const std::exception& e) {
    std::cerr << "sens: error: " << printable(e.what()) << "\n";
    return 1;
  } catch (...) {
    std::cerr << "sens: error: an unknown exception\n";
    return 1;
  }
  return 0;
}
