// sens: the command-line tool. list, propagate, validate.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sens/compare.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/plugin/registry.hpp>
#include <string>
#include <vector>

#include "cli_input.hpp"
#include "cli_output.hpp"
#include "ocp_command.hpp"

namespace {

using namespace sens;

void add_problem_flags(CLI::App* cmd, cli::ProblemArgs& a, bool allow_order0) {
  cmd->add_option("--state", a.state, "initial state x1,...,xn");
  cmd->add_option("--elements", a.elements,
                  "initial orbital elements a=..,e=..,i=..,raan=..,argp=..,nu=.. (angles in degrees)");
  cmd->add_option("--control", a.control, "controls u1,...,um held constant over the propagation");
  cmd->add_option("--tof", a.tof, "time of flight in the model's time unit (negative: backwards)")->required();
  cmd->add_option("--t0", a.t0, "initial time (default 0)");
  cmd->add_option("--order", a.order,
                  allow_order0 ? "0: state, 1: + STM, 2: + STT (default 1)" : "1: STM, 2: + STT (default 1)")
      ->check(CLI::Range(allow_order0 ? 0 : 1, 2));
  cmd->add_option("--rtol", a.rtol, "relative tolerance (default 1e-14)");
  cmd->add_option("--atol", a.atol, "absolute tolerance (default 1e-14)");
  cmd->add_option("--param", a.params, "model parameter NAME=VALUE (repeatable)");
  cmd->add_option("--option", a.options, "backend option KEY=VALUE (repeatable)");
}

// Adds the names of the backends that do support the order to an unsupported-order error.
[[noreturn]] void rethrow_with_supporting(const Registry& reg, const Error& e, int order) {
  std::string names;
  for (const auto& info : reg.discover()) {
    if (info.kind != PluginKind::backend) continue;
    try {
      auto b = reg.load_backend(info.path.string());
      const auto o = b->orders();
      if (std::find(o.begin(), o.end(), order) != o.end()) names += (names.empty() ? "" : ", ") + info.name;
    } catch (const Error&) {
    }
  }
  throw Error(ErrorKind::unsupported,
              fmt::format("{}; backends that compute order {}: {}", e.what(), order, names.empty() ? "none" : names));
}

Result run_one(const Registry& reg, const Dynamics& d, const SensitivityBackend& b, const Problem& p) {
  try {
    return sens::propagate(d, b, p);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::unsupported) rethrow_with_supporting(reg, e, p.order);
    throw;
  }
}

int cmd_list(const Registry& reg, bool json) {
  std::vector<PluginProblem> problems;
  const auto infos = reg.discover(&problems);
  nlohmann::json out = {{"models", nlohmann::json::array()},
                        {"backends", nlohmann::json::array()},
                        {"problems", nlohmann::json::array()}};
  std::string text;
  for (const auto& info : infos) {
    nlohmann::json j = {{"name", info.name}, {"description", info.description}, {"path", info.path.string()}};
    try {
      if (info.kind == PluginKind::model) {
        auto d = reg.load_model(info.path.string());
        j["state_dim"] = d->state_dim();
        j["control_dim"] = d->control_dim();
        nlohmann::json ps = nlohmann::json::array();
        std::string ptext;
        for (const auto& s : d->parameter_specs()) {
          ps.push_back(
              {{"name", s.name}, {"default", s.default_value}, {"unit", s.unit}, {"description", s.description}});
          ptext += fmt::format(" {}={:g} [{}]", s.name, s.default_value, s.unit);
        }
        j["parameters"] = ps;
        out["models"].push_back(j);
        text += fmt::format("  model    {:<18} n={} m={}{}  -- {}\n", info.name, d->state_dim(), d->control_dim(),
                            ptext, info.description);
      } else {
        auto b = reg.load_backend(info.path.string());
        j["orders"] = b->orders();
        j["exact"] = b->exact();
        nlohmann::json os = nlohmann::json::array();
        std::string otext;
        for (const auto& o : b->options()) {
          os.push_back({{"name", o.name}, {"default", o.default_value}, {"description", o.description}});
          otext += fmt::format(" {}={}", o.name, o.default_value);
        }
        j["options"] = os;
        out["backends"].push_back(j);
        text += fmt::format("  backend  {:<18} orders {}{}  -- {}\n", info.name, fmt::join(b->orders(), ","),
                            otext.empty() ? "" : " options" + otext, info.description);
      }
    } catch (const Error& e) {
      problems.push_back({info.path, e.what()});
    }
  }
  for (const auto& p : problems) {
    out["problems"].push_back({{"path", p.path.string()}, {"reason", p.reason}});
    text += fmt::format("  problem  {}: {}\n", p.path.string(), p.reason);
  }
  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::string dirs;
    for (const auto& d : reg.search_path()) dirs += (dirs.empty() ? "" : ":") + d.string();
    std::cout << "plugins on " << dirs << ":\n" << text;
  }
  return 0;
}

int cmd_propagate(const Registry& reg, const std::string& model, const std::string& backend, const cli::ProblemArgs& a,
                  const std::string& json_path) {
  auto d = reg.load_model(model);
  auto b = reg.load_backend(backend);
  const Problem p = cli::build_problem(*d, a);
  const Result r = run_one(reg, *d, *b, p);
  if (!json_path.empty()) {
    cli::write_output(json_path,
                      cli::result_json(std::string(d->name()), std::string(b->name()), p.x0, r).dump(2) + "\n");
    if (json_path == "-") return 0;
  }
  std::cout << cli::summary_text(std::string(d->name()), std::string(b->name()), r);
  return 0;
}

// One row of `sens validate`.
struct ValidateRow {
  std::shared_ptr<SensitivityBackend> backend;
  Problem problem;
  Result result;
  std::string unavailable;  // why it did not run (only with --backends all)
};

int cmd_validate(const Registry& reg, const std::string& model, const std::string& backends_csv,
                 const cli::ProblemArgs& a, const std::string& tolerance_text, const std::string& json_path) {
  const double tolerance = cli::parse_number(tolerance_text, "--tolerance");
  if (!(tolerance > 0))
    throw Error(ErrorKind::invalid_input,
                fmt::format("--tolerance must be positive, but {} was given", tolerance_text));
  auto d = reg.load_model(model);
  const Problem p = cli::build_problem(*d, a);

  // Each backend runs at the highest order it supports up to --order (`dual` gives the STM of an
  // order-2 comparison) and is compared on what it computed. --backends all: every backend found,
  // `variational` first as the reference, skipping those that cannot run here (no GPU).
  const bool all = backends_csv == "all";
  std::vector<ValidateRow> rows;
  if (all) {
    for (const auto& info : reg.discover())
      if (info.kind == PluginKind::backend) rows.push_back({reg.load_backend(info.path.string()), p, {}, {}});
    std::stable_partition(rows.begin(), rows.end(),
                          [](const ValidateRow& r) { return r.backend->name() == "variational"; });
    if (rows.empty()) throw Error(ErrorKind::not_found, "no backend plugins were found on the search path");
  } else {
    for (std::size_t s = 0;;) {
      const auto c = backends_csv.find(',', s);
      const auto name = backends_csv.substr(s, c == std::string::npos ? std::string::npos : c - s);
      if (name.empty())
        throw Error(ErrorKind::invalid_input, fmt::format("--backends: empty backend name in '{}'", backends_csv));
      rows.push_back({reg.load_backend(name), p, {}, {}});
      if (c == std::string::npos) break;
      s = c + 1;
    }
  }
  // --option KEY=VALUE goes to every backend that has KEY; BACKEND.KEY=VALUE to that backend only.
  for (auto& row : rows) row.problem.options.clear();
  for (const auto& [key, value] : p.options) {
    bool used = false;
    for (auto& row : rows) {
      std::string bkey = key;
      const std::string prefix = std::string(row.backend->name()) + ".";
      if (key.rfind(prefix, 0) == 0) {
        bkey = key.substr(prefix.size());
      } else if (key.find('.') != std::string::npos) {
        continue;
      }
      const auto specs = row.backend->options();
      if (key != bkey || std::any_of(specs.begin(), specs.end(), [&](const OptionSpec& o) { return o.name == bkey; })) {
        row.problem.options[bkey] = value;  // an unknown qualified key is refused by the backend
        used = true;
      }
    }
    if (!used) {
      throw Error(
          ErrorKind::not_found,
          fmt::format("--option {}: none of the backends {} has this option (use BACKEND.KEY=VALUE for one backend)",
                      key, backends_csv));
    }
  }
  for (auto& row : rows) {
    {
      const auto o = row.backend->orders();
      int best = -1;
      for (int k : o)
        if (k >= 1 && k <= p.order) best = std::max(best, k);
      if (best < 0) {
        if (!all) {
          throw Error(ErrorKind::unsupported,
                      fmt::format("backend '{}' computes no order in [1, {}]; it supports order {}",
                                  row.backend->name(), p.order, fmt::join(o, ", ")));
        }
        row.unavailable = fmt::format("computes no order in [1, {}]", p.order);
        continue;
      }
      row.problem.order = best;
    }
    try {
      row.result = run_one(reg, *d, *row.backend, row.problem);
    } catch (const Error& e) {
      if (!all || e.kind() != ErrorKind::device) throw;
      row.unavailable = e.what();
    }
  }
  const ValidateRow* ref = nullptr;
  for (const auto& row : rows)
    if (row.unavailable.empty()) {
      ref = &row;
      break;
    }
  if (!ref) throw Error(ErrorKind::unsupported, "none of the backends could run this problem");

  bool pass = true;
  nlohmann::json jrows = nlohmann::json::array();
  const bool controls = d->control_dim() > 0;
  std::string table = fmt::format(
      "model {}  order {}  reference {}  tolerance {:g} (exact backends; approximations are shown, not checked)\n",
      d->name(), p.order, ref->backend->name(), tolerance);
  table += fmt::format("{:<20} {:>5} {:>10} {:>7} {:>12} {:>12} {:>12}{}  {}\n", "backend", "order", "seconds", "steps",
                       "xf", "stm", "stt", controls ? fmt::format(" {:>12}", "dxf_du") : "", "status");
  const Result& rr = ref->result;
  for (const auto& row : rows) {
    const auto& b = *row.backend;
    if (!row.unavailable.empty()) {
      table += fmt::format("{:<20} {:>5} {:>10} {:>7} {:>12} {:>12} {:>12}{}  unavailable: {}\n", b.name(), "-", "-",
                           "-", "-", "-", "-", controls ? fmt::format(" {:>12}", "-") : "", row.unavailable);
      jrows.push_back({{"backend", b.name()}, {"unavailable", row.unavailable}});
      continue;
    }
    const Result& r = row.result;
    const bool has_stm = r.order >= 1 && rr.order >= 1;
    const bool has_stt = r.order >= 2 && rr.order >= 2;
    const bool has_du = controls && !r.dxf_du.empty() && !rr.dxf_du.empty();
    const double dx = max_relative_difference(r.xf, rr.xf);
    const double dm = has_stm ? max_relative_difference(r.stm, rr.stm) : 0.0;
    const double dt = has_stt ? max_relative_difference(r.stt, rr.stt) : 0.0;
    const double du = has_du ? max_relative_difference(r.dxf_du, rr.dxf_du) : 0.0;
    const bool within = dx <= tolerance && dm <= tolerance && dt <= tolerance && du <= tolerance;
    const bool checked = b.exact();
    if (checked) pass = pass && within;
    auto cell = [](double v, bool present) {
      return present ? fmt::format("{:12.3e}", v) : fmt::format("{:>12}", "-");
    };
    const char* status = &row == ref ? "reference" : !checked ? "approximation" : within ? "ok" : "MISMATCH";
    table += fmt::format("{:<20} {:>5} {:>10.4f} {:>7} {} {} {}{}  {}\n", b.name(), r.order, r.seconds, r.steps,
                         cell(dx, true), cell(dm, has_stm), cell(dt, has_stt), controls ? " " + cell(du, has_du) : "",
                         status);
    nlohmann::json j = {{"backend", b.name()}, {"order", r.order}, {"seconds", r.seconds},      {"steps", r.steps},
                        {"exact", checked},    {"xf", dx},         {"pass", !checked || within}};
    if (has_stm) j["stm"] = dm;
    if (has_stt) j["stt"] = dt;
    if (has_du) j["dxf_du"] = du;
    jrows.push_back(j);
  }
  table += pass ? "all exact backends agree within the tolerance\n"
                : "some exact backends differ by more than the tolerance\n";
  if (!json_path.empty()) {
    nlohmann::json j = {{"model", d->name()},     {"order", p.order},  {"reference", ref->backend->name()},
                        {"tolerance", tolerance}, {"backends", jrows}, {"pass", pass}};
    cli::write_output(json_path, j.dump(2) + "\n");
  }
  if (json_path != "-") std::cout << table;
  return pass ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sens: sensitivities (STM, STT) of trajectories with interchangeable derivative backends"};
  app.require_subcommand(1);
  bool list_json = false;
  auto* list = app.add_subcommand("list", "list the model and backend plugins found on the search path");
  list->add_flag("--json", list_json, "print JSON");

  std::string model, backend, backends, json_path, tolerance = "1e-12";
  cli::ProblemArgs pa, va;
  auto* prop = app.add_subcommand("propagate", "propagate one problem with one backend");
  prop->add_option("--model", model, "model plugin name or .so path")->required();
  prop->add_option("--backend", backend, "backend plugin name or .so path")->required();
  prop->add_option("--json", json_path, "write the result as JSON to PATH, or - for standard output");
  add_problem_flags(prop, pa, true);

  auto* val = app.add_subcommand("validate", "run several backends on one problem and compare them with the first");
  val->add_option("--model", model, "model plugin name or .so path")->required();
  val->add_option("--backends", backends, "comma-separated backends (the first is the reference), or all")->required();
  val->add_option("--tolerance", tolerance, "largest accepted max relative difference (default 1e-12)");
  val->add_option("--json", json_path, "write the comparison as JSON to PATH, or - for standard output");
  add_problem_flags(val, va, false);

  auto ocp_cmd = cli::add_ocp_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line naming the bad flag or value (CLI11's own report adds a second line).
    std::cerr << "sens: error: " << e.what() << " (see sens --help)\n";
    return 1;
  }
  try {
    const Registry reg;
    if (cli::ocp_command_selected(*ocp_cmd)) return cli::run_ocp_command(reg, *ocp_cmd);
    if (*list) return cmd_list(reg, list_json);
    if (*prop) return cmd_propagate(reg, model, backend, pa, json_path);
    if (*val) return cmd_validate(reg, model, backends, va, tolerance, json_path);
  } catch (const Error& e) {
    std::cerr << "sens: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "sens: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
