#include "propagate_command.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <string>
#include <vector>

#include "cli_input.hpp"
#include "output_file.hpp"
#include "result_format.hpp"
#include "run_control.hpp"

namespace sens::cli {

struct PropagateCommand {
  CLI::App* cmd = nullptr;
  std::string model, backend, json;
  ProblemArgs args;
  std::vector<ForeignOption> foreign;
};

std::shared_ptr<PropagateCommand> add_propagate_command(CLI::App& app) {
  auto c = std::make_shared<PropagateCommand>();
  c->cmd = app.add_subcommand("propagate", "propagate one problem with one backend");
  c->cmd->add_option("--model", c->model, "model plugin name or .so path")->required();
  c->cmd->add_option("--backend", c->backend, "backend plugin name or .so path")->required();
  c->cmd->add_option("--json", c->json, "write the result as JSON to PATH, or - for standard output");
  add_problem_options(*c->cmd, c->args, true);
  add_foreign_option(*c->cmd, c->foreign, "--tolerance", "validate", "propagate compares nothing");
  add_foreign_option(*c->cmd, c->foreign, "--backends", "validate", "propagate takes one --backend");
  return c;
}

bool propagate_command_selected(const PropagateCommand& cmd) { return cmd.cmd->parsed(); }

namespace {

// "backend 'dual' does not compute order 2; it supports order 1; backends that compute order 2:
// variational, ...". Every backend on the search path is loaded to find out; one that fails to
// load, in any way, is left out of the list.
Error unsupported_order(const Registry& reg, const SensitivityBackend& b, int order) {
  std::vector<std::string> names;
  for (const auto& info : reg.discover()) {
    if (info.kind != PluginKind::backend) continue;
    try {
      if (reg.load_backend(info.path.string())->computes(order)) names.push_back(info.name);
    } catch (...) {
    }
  }
  return Error(ErrorKind::unsupported,
               fmt::format("backend '{}' does not compute order {}; it supports order {}; backends that compute "
                           "order {}: {}",
                           b.name(), order, fmt::join(b.orders(), ", "), order,
                           names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
}

}  // namespace

int run_propagate_command(const Registry& reg, const PropagateCommand& cmd) {
  refuse_foreign_options(cmd.foreign, "propagate");
  const auto model_path = reg.resolve(PluginKind::model, cmd.model);
  const auto backend_path = reg.resolve(PluginKind::backend, cmd.backend);
  OutputSet out({model_path, backend_path});
  const bool json = !cmd.json.empty();
  const auto json_target = json ? out.declare_file("--json", cmd.json) : 0;

  const auto d = reg.load_model(model_path.string());
  const auto b = reg.load_backend(backend_path.string());
  Problem p = build_problem(*d, cmd.args);
  if (!b->computes(p.order)) throw unsupported_order(reg, *b, p.order);
  // Cooperative to the end: a signal held back by the commit is only recorded; the outputs stand.
  const CooperativeScope cooperative;
  const Result r = run_monitored(cmd.args.progress, [&](Monitor& monitor) {
    p.monitor = &monitor;
    Result res = sens::propagate(*d, *b, p);
    res.throw_if_failed();  // a numerical failure is an error of the command (exit 1, no output)
    return res;
  });

  const std::string model_name(d->name()), backend_name(b->name());
  if (json) out.set_text(json_target, json_text(result_json(model_name, backend_name, p.x0, r, p.wrt)));
  if (cmd.json != "-") out.append_stdout(summary_text(model_name, backend_name, r));
  out.commit();
  return 0;
}

}  // namespace sens::cli
