#include "validate_command.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <sens/error.hpp>
#include <sens/validation.hpp>
#include <string>
#include <vector>

#include "cli_input.hpp"
#include "output_file.hpp"
#include "result_format.hpp"
#include "run_control.hpp"
#include "terminal_text.hpp"

namespace sens::cli {

struct ValidateCommand {
  CLI::App* cmd = nullptr;
  std::string model, backends, json, tolerance = "1e-12";
  bool no_rounding_bound = false;
  ProblemArgs args;
  std::vector<ForeignOption> foreign;
};

std::shared_ptr<ValidateCommand> add_validate_command(CLI::App& app) {
  auto c = std::make_shared<ValidateCommand>();
  c->cmd = app.add_subcommand("validate", "run several backends on one problem and compare them with a reference");
  c->cmd->add_option("--model", c->model, "model plugin name or .so path")->required();
  c->cmd
      ->add_option("--backends", c->backends,
                   "comma-separated backends, or all; the reference is the first that computes the highest order")
      ->required();
  c->cmd->add_option("--tolerance", c->tolerance,
                     "largest accepted max relative difference (default 1e-12), or the run's rounding bound "
                     "(16 eps per step) where that is larger");
  c->cmd->add_flag("--no-rounding-bound", c->no_rounding_bound,
                   "check exact backends against --tolerance alone, not against the run's rounding bound");
  c->cmd->add_option("--json", c->json, "write the comparison as JSON to PATH, or - for standard output");
  add_problem_options(*c->cmd, c->args, false);
  add_foreign_option(*c->cmd, c->foreign, "--backend", "propagate", "validate takes --backends B1,B2,...");
  return c;
}

bool validate_command_selected(const ValidateCommand& cmd) { return cmd.cmd->parsed(); }

namespace {

using nlohmann::json;

// One backend asked for: its file, and the object or why it did not load.
struct Candidate {
  std::string name;
  std::filesystem::path path;
  std::shared_ptr<const SensitivityBackend> backend;
  std::string load_error;
};

std::vector<Candidate> candidates(const Registry& reg, const std::string& list) {
  std::vector<Candidate> out;
  if (list == "all") {
    for (const auto& info : reg.discover())
      if (info.kind == PluginKind::backend) out.push_back({info.name, info.path, nullptr, {}});
    std::stable_partition(out.begin(), out.end(), [](const Candidate& c) { return c.name == "variational"; });
    if (out.empty()) throw Error(ErrorKind::not_found, "no backend plugins were found on the search path");
    return out;
  }
  for (std::size_t s = 0;;) {
    const auto c = list.find(',', s);
    const auto name = list.substr(s, c == std::string::npos ? std::string::npos : c - s);
    if (name.empty())
      throw Error(ErrorKind::invalid_input, fmt::format("--backends: empty backend name in '{}'", list));
    out.push_back({name, reg.resolve(PluginKind::backend, name), nullptr, {}});
    if (c == std::string::npos) break;
    s = c + 1;
  }
  return out;
}

std::string cell(const std::optional<double>& v) {
  return v ? fmt::format("{:12.3e}", *v) : fmt::format("{:>12}", "-");
}

std::string names(const std::vector<Quantity>& qs) {
  std::vector<std::string> s;
  for (Quantity q : qs) s.emplace_back(to_string(q));
  return s.empty() ? std::string("-") : fmt::format("{}", fmt::join(s, ","));
}

std::string status_text(const BackendValidation& row) {
  switch (row.status) {
    case ValidationStatus::mismatch:
      return fmt::format("MISMATCH ({})", names(row.beyond_tolerance));
    case ValidationStatus::unavailable:
    case ValidationStatus::failed:
      return fmt::format("{}: {}", to_string(row.status), printable(row.message));
    default:
      return to_string(row.status);
  }
}

std::string table(const ValidationReport& r, bool controls) {
  const std::string reference = r.reference ? r.backends[*r.reference].backend : std::string("none");
  const std::string bound =
      r.rounding_bound > 0.0 && r.reference
          ? fmt::format(", rounding bound {:.2g} (16 eps x {} steps)", r.rounding_bound, r.backends[*r.reference].steps)
          : "";
  std::string t = fmt::format(
      "model {}  order {}  reference {}  tolerance {:g}{} (exact backends; approximations are shown, not checked)\n",
      r.model, r.order, reference, r.tolerance, bound);
  if (!r.reference_note.empty()) t += fmt::format("reference {}: {}\n", reference, r.reference_note);
  const std::string du_head = controls ? fmt::format(" {:>12}", "dxf_du") : "";
  t += fmt::format("{:<20} {:>5} {:>10} {:>7} {:>12} {:>12} {:>12}{}  {:<19} {}\n", "backend", "order", "seconds",
                   "steps", "xf", "stm", "stt", du_head, "compared", "status");
  bool mismatch = false, not_run = false;
  for (const auto& row : r.backends) {
    const bool ran = row.order >= 0;
    const std::string du = controls ? " " + cell(row.dxf_du) : "";
    t += fmt::format("{:<20} {:>5} {:>10} {:>7} {} {} {}{}  {:<19} {}\n", row.backend,
                     ran ? std::to_string(row.order) : "-", ran ? fmt::format("{:.4f}", row.seconds) : "-",
                     ran ? std::to_string(row.steps) : "-", cell(row.xf), cell(row.stm), cell(row.stt), du,
                     names(row.compared), status_text(row));
    mismatch = mismatch || row.status == ValidationStatus::mismatch;
    not_run = not_run || (!row.pass && row.status != ValidationStatus::mismatch);
  }
  const char* limit = r.limit > r.tolerance ? "the rounding bound" : "the tolerance";
  if (r.pass) return t + fmt::format("all exact backends agree within {}\n", limit);
  if (mismatch) t += fmt::format("some exact backends differ by more than {}\n", limit);
  if (!r.reference) {
    t += "no backend ran; nothing was compared\n";
  } else if (not_run) {
    t += "some backends did not run (see their status)\n";
  }
  return t;
}

json report_json(const ValidationReport& r) {
  json rows = json::array();
  for (const auto& row : r.backends) {
    json j = {{"backend", row.backend}, {"status", to_string(row.status)}, {"exact", row.exact}, {"pass", row.pass}};
    if (row.order >= 0) {
      j["order"] = row.order;
      j["seconds"] = row.seconds;
      j["steps"] = row.steps;
    }
    json compared = json::array();
    for (Quantity q : row.compared) compared.push_back(to_string(q));
    if (row.order >= 0) j["compared"] = compared;
    if (row.xf) j["xf"] = *row.xf;
    if (row.stm) j["stm"] = *row.stm;
    if (row.stt) j["stt"] = *row.stt;
    if (row.dxf_du) j["dxf_du"] = *row.dxf_du;
    if (!row.beyond_tolerance.empty()) {
      json beyond = json::array();
      for (Quantity q : row.beyond_tolerance) beyond.push_back(to_string(q));
      j["beyond_tolerance"] = beyond;
    }
    if (!row.message.empty()) j["message"] = row.message;
    if (!row.lineage.empty()) j["lineage"] = row.lineage;
    rows.push_back(j);
  }
  return {{"model", r.model},
          {"order", r.order},
          {"reference", r.reference ? json(r.backends[*r.reference].backend) : json(nullptr)},
          {"reference_note", r.reference_note},
          {"tolerance", r.tolerance},
          {"rounding_bound", r.rounding_bound},
          {"limit", r.limit},
          {"backends", rows},
          {"pass", r.pass}};
}

}  // namespace

int run_validate_command(const Registry& reg, const ValidateCommand& cmd) {
  refuse_foreign_options(cmd.foreign, "validate");
  ValidationOptions options;
  options.tolerance = parse_number(cmd.tolerance, "--tolerance");
  if (!(options.tolerance > 0))
    throw Error(ErrorKind::invalid_input, fmt::format("--tolerance must be positive, but {} was given", cmd.tolerance));
  options.skip_unavailable = cmd.backends == "all";
  options.rounding_bound = !cmd.no_rounding_bound;
  const auto model_path = reg.resolve(PluginKind::model, cmd.model);
  std::vector<Candidate> wanted = candidates(reg, cmd.backends);
  std::vector<std::filesystem::path> inputs = {model_path};
  for (const auto& c : wanted) inputs.push_back(c.path);
  OutputSet out(inputs);
  const bool json_out = !cmd.json.empty();
  const auto json_target = json_out ? out.declare_file("--json", cmd.json) : 0;

  const auto d = reg.load_model(model_path.string());
  std::vector<std::shared_ptr<const SensitivityBackend>> loaded;
  for (auto& c : wanted) {
    try {
      c.backend = reg.load_backend(c.path.string());
      loaded.push_back(c.backend);
    } catch (const std::exception& e) {
      if (!options.skip_unavailable) throw;  // an explicit list names what must load
      c.load_error = e.what();
    } catch (...) {
      if (!options.skip_unavailable) throw;
      c.load_error = "loading it threw something that is not an exception";
    }
  }
  if (loaded.empty()) throw Error(ErrorKind::plugin, "none of the backends could be loaded");
  Problem p = build_problem(*d, cmd.args);
  // Cooperative to the end: a signal held back by the commit is only recorded; the outputs stand.
  const CooperativeScope cooperative;
  ValidationReport report = run_monitored(cmd.args.progress, [&](Monitor& monitor) {
    p.monitor = &monitor;
    return validate_backends(*d, loaded, p, options);
  });

  // The backends that did not load, as failed rows in their places.
  std::vector<BackendValidation> rows;
  std::size_t next = 0;
  std::optional<std::size_t> reference;
  for (const auto& c : wanted) {
    if (c.backend) {
      if (report.reference == next) reference = rows.size();
      rows.push_back(std::move(report.backends[next++]));
    } else {
      BackendValidation failed;
      failed.backend = c.name;
      failed.status = ValidationStatus::failed;
      failed.message = c.load_error;
      rows.push_back(std::move(failed));
      report.pass = false;
    }
  }
  report.backends = std::move(rows);
  report.reference = reference;

  if (json_out) out.set_text(json_target, json_text(report_json(report)));
  if (cmd.json != "-") out.append_stdout(table(report, d->control_dim() > 0));
  out.commit();
  return report.pass ? 0 : 2;
}

}  // namespace sens::cli
