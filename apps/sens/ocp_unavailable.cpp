// `sens ocp` in a build without IPOPT (SENS_WITH_OCP=OFF, or IPOPT not found at configure time):
// the subcommand exists, so that `sens ocp ...` gets a plain answer instead of "unknown command".
#include <memory>
#include <sens/error.hpp>

#include "ocp_command.hpp"

namespace sens::cli {

struct OcpCommand {
  CLI::App* sub = nullptr;
};

std::shared_ptr<OcpCommand> add_ocp_command(CLI::App& app) {
  auto cmd = std::make_shared<OcpCommand>();
  cmd->sub = app.add_subcommand("ocp", "optimal control (not available: this sens was built without IPOPT)");
  cmd->sub->allow_extras();
  cmd->sub->prefix_command();
  return cmd;
}

bool ocp_command_selected(const OcpCommand& cmd) { return cmd.sub != nullptr && cmd.sub->parsed(); }

int run_ocp_command(const sens::Registry&, const OcpCommand&) {
  throw sens::Error(
      sens::ErrorKind::unsupported,
      "sens ocp: this sens was built without the optimal-control part (IPOPT was not found at configure time, or "
      "SENS_WITH_OCP=OFF); install coinor-libipopt-dev and reconfigure");
}

}  // namespace sens::cli
