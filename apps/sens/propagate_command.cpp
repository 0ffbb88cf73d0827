#include "propagate_command.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <sens/batch.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/integrator/methods.hpp>
#include <string>
#include <thread>
#include <vector>

#include "batch_input.hpp"
#include "cli_input.hpp"
#include "output_file.hpp"
#include "result_format.hpp"
#include "run_control.hpp"
#include "terminal_text.hpp"

namespace sens::cli {

struct PropagateCommand {
  CLI::App* cmd = nullptr;
  std::string model, backend, json;
  std::string batch, threads;
  CLI::Option* tof = nullptr;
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
  // Not required with --batch, whose file may have a tof column; run_propagate_command checks.
  c->tof = c->cmd->get_option("--tof");
  c->tof->required(false);
  c->cmd->add_option("--batch", c->batch,
                     "propagate every row of FILE (CSV with a header naming the columns: state names, tof, t0, "
                     "control names; or a JSON array of states) and write one JSON object with a results array");
  c->cmd->add_option("--threads", c->threads, "CPU threads for --batch (default: the cores)");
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

// "0,0,...,0" with n components.
std::string zero_state(int n) {
  std::string s = "0";
  for (int i = 1; i < n; ++i) s += ",0";
  return s;
}

// A positive integer for --threads.
int parse_threads(const std::string& text) {
  const double v = parse_number(text, "--threads");
  if (!(v >= 1.0) || v != static_cast<double>(static_cast<int>(std::min(v, 1e9))) || v > 4096.0)
    throw Error(ErrorKind::invalid_input,
                fmt::format("--threads must be an integer from 1 to 4096, but '{}' was given", text));
  return static_cast<int>(v);
}

// `sens propagate --batch FILE`: exit 0 when every row succeeded, 2 when some row failed
// numerically (the output is written all the same, each failing row with its status and message),
// 1 for an error (nothing written).
int run_propagate_batch(const Registry& reg, const PropagateCommand& cmd, const std::filesystem::path& model_path,
                        const std::filesystem::path& backend_path) {
  OutputSet out({model_path, backend_path, std::filesystem::path(cmd.batch)});
  const bool json = !cmd.json.empty();
  const auto json_target = json ? out.declare_file("--json", cmd.json) : 0;
  const int threads = cmd.threads.empty() ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))
                                          : parse_threads(cmd.threads);

  const auto d = reg.load_model(model_path.string());
  const auto b = reg.load_backend(backend_path.string());
  ProblemArgs args = cmd.args;
  const bool have_state = !args.state.empty() || !args.elements.empty();
  const bool have_tof = cmd.tof->count() > 0;
  if (!have_state) args.state = zero_state(d->state_dim());  // every row gives its state (checked)
  if (!have_tof) args.tof = "0";                             // every row gives its tof (checked)
  Problem base = build_problem(*d, args);
  if (!have_state) base.x0.clear();
  if (!b->computes(base.order)) throw unsupported_order(reg, *b, base.order);
  const BatchRows rows = read_batch_file(cmd.batch, *d, base, have_state, have_tof);
  // Every row checked here, named as in the file, before any work.
  for (std::size_t i = 0; i < rows.problems.size(); ++i) {
    try {
      validate(*d, *b, rows.problems[i]);
    } catch (const Error& e) {
      throw Error(e.kind(), rows.format == "csv"
                                ? fmt::format("--batch {}: line {} (row {}): {}", cmd.batch, i + 2, i + 1, e.what())
                                : fmt::format("--batch {}: row {}: {}", cmd.batch, i + 1, e.what()));
    }
  }

  const CooperativeScope cooperative;
  BatchProgress progress(cmd.args.progress);
  BatchOptions options;
  options.threads = threads;
  std::size_t done = 0;
  options.progress = [&](std::size_t finished, std::size_t total) {
    done = finished;
    return progress(finished, total);
  };
  const std::vector<Result> results = propagate_batch(*d, *b, rows.problems, options);
  progress.finish();
  check_interrupted(fmt::format("after {} of {} rows", done, results.size()));

  const std::string model_name(d->name()), backend_name(b->name());
  std::size_t failed = 0;
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (!results[i].ok()) ++failed;
    list.push_back(result_json(model_name, backend_name, rows.problems[i].x0, results[i], base.wrt));
  }
  if (json) {
    nlohmann::json j;
    j["model"] = model_name;
    j["backend"] = backend_name;
    j["order"] = base.order;
    j["batch"] = cmd.batch;
    j["format"] = rows.format;
    j["columns"] = rows.columns;
    j["rows"] = results.size();
    j["succeeded"] = results.size() - failed;
    j["failed"] = failed;
    j["threads"] = threads;
    if (have_state) j["x0"] = base.x0;
    j["t0"] = base.t0;
    if (have_tof) j["tof"] = base.tf - base.t0;
    if (!base.u.empty()) j["u"] = base.u;
    j["rtol"] = base.integrator.rtol;
    j["atol"] = base.integrator.atol;
    j["method"] = to_string(base.integrator.method);
    j["max_steps"] = base.integrator.max_steps;
    if (!base.wrt.empty()) j["wrt"] = base.wrt;
    if (!base.times.empty()) j["times"] = base.times;
    j["options"] = base.options;
    j["results"] = std::move(list);
    out.set_text(json_target, json_text(j));
  }
  if (cmd.json != "-") {
    std::string s = fmt::format(
        "model {}  backend {}  order {}  batch {} ({} rows, {} threads): {} succeeded, {} failed\n", model_name,
        backend_name, base.order, cmd.batch, results.size(), threads, results.size() - failed, failed);
    std::size_t shown = 0;
    for (std::size_t i = 0; i < results.size() && shown < 20; ++i) {
      if (results[i].ok()) continue;
      s += fmt::format("row {}: {}: {}\n", i + 1, to_string(results[i].status), printable(results[i].message));
      ++shown;
    }
    if (failed > shown) s += fmt::format("... and {} more failed rows (see --json)\n", failed - shown);
    out.append_stdout(s);
  }
  out.commit();
  return failed == 0 ? 0 : 2;
}

}  // namespace

int run_propagate_command(const Registry& reg, const PropagateCommand& cmd) {
  refuse_foreign_options(cmd.foreign, "propagate");
  const auto model_path = reg.resolve(PluginKind::model, cmd.model);
  const auto backend_path = reg.resolve(PluginKind::backend, cmd.backend);
  if (!cmd.batch.empty()) return run_propagate_batch(reg, cmd, model_path, backend_path);
  if (!cmd.threads.empty())
    throw Error(ErrorKind::invalid_input, "--threads is an option of `sens propagate --batch`; give --batch FILE");
  if (cmd.tof->count() == 0) throw Error(ErrorKind::invalid_input, "--tof is required");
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
