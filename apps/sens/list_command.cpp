#include "list_command.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <exception>
#include <nlohmann/json.hpp>
#include <sens/error.hpp>
#include <sens/integrator/methods.hpp>
#include <string>
#include <vector>

#include "output_file.hpp"
#include "terminal_text.hpp"

namespace sens::cli {

struct ListCommand {
  CLI::App* cmd = nullptr;
  bool json = false;
};

std::shared_ptr<ListCommand> add_list_command(CLI::App& app) {
  auto c = std::make_shared<ListCommand>();
  c->cmd = app.add_subcommand("list",
                              "list the model and backend plugins found on the search path, and the integration "
                              "methods (--method)");
  c->cmd->add_flag("--json", c->json, "print JSON");
  return c;
}

bool list_command_selected(const ListCommand& cmd) { return cmd.cmd->parsed(); }

namespace {

using nlohmann::json;

// The plugin's details, from the object it creates; throws what loading throws.
void describe_model(const Registry& reg, const PluginInfo& info, json& j, std::string& text) {
  const auto d = reg.load_model(info.path.string());
  j["state_dim"] = d->state_dim();
  j["control_dim"] = d->control_dim();
  json ps = json::array();
  std::string ptext;
  for (const auto& s : d->parameter_specs()) {
    ps.push_back({{"name", s.name}, {"default", s.default_value}, {"unit", s.unit}, {"description", s.description}});
    ptext += fmt::format(" {}={} [{}]", printable(s.name), s.default_value, printable(s.unit));
  }
  j["parameters"] = ps;
  json names = json::array(), units = json::array(), cnames = json::array(), cunits = json::array();
  std::string stext;
  for (int i = 0; i < d->state_dim(); ++i) {
    names.push_back(d->state_name(i));
    units.push_back(d->state_unit(i));
    const std::string unit = d->state_unit(i);
    stext += fmt::format("{}{}{}", i ? "," : "", printable(d->state_name(i)),
                         unit.empty() ? "" : " [" + printable(unit) + "]");
  }
  for (int k = 0; k < d->control_dim(); ++k) {
    cnames.push_back(d->control_name(k));
    cunits.push_back(d->control_unit(k));
  }
  j["state_names"] = names;
  j["state_units"] = units;
  j["control_names"] = cnames;
  j["control_units"] = cunits;
  text += fmt::format("  model    {:<18} n={} m={}{}  -- {}\n", info.name, d->state_dim(), d->control_dim(), ptext,
                      printable(info.description));
  text += fmt::format("           {:<18} state ({})\n", "", stext);
}

void describe_backend(const Registry& reg, const PluginInfo& info, json& j, std::string& text) {
  const auto b = reg.load_backend(info.path.string());
  j["orders"] = b->orders();
  j["exact"] = b->exact();
  json os = json::array();
  std::string otext;
  for (const auto& o : b->options()) {
    os.push_back({{"name", o.name}, {"default", o.default_value}, {"description", o.description}});
    otext += fmt::format(" {}={}", printable(o.name), printable(o.default_value));
  }
  j["options"] = os;
  text += fmt::format("  backend  {:<18} orders {}{}  -- {}\n", info.name, fmt::join(b->orders(), ","),
                      otext.empty() ? "" : " options" + otext, printable(info.description));
}

// The integration methods every backend takes (--method), the default first.
void describe_methods(json& out, std::string& text) {
  for (Method m : all_methods) {
    with_tableau(m, [&](auto tab) {
      using T = decltype(tab);
      out["methods"].push_back({{"name", to_string(m)},
                                {"description", method_description(m)},
                                {"stages", T::stages},
                                {"order", T::order},
                                {"embedded_order", T::embedded_order},
                                {"default", m == IntegratorOptions{}.method}});
    });
    text += fmt::format("  method   {:<18} -- {}\n", to_string(m), method_description(m));
  }
}

}  // namespace

int run_list_command(const Registry& reg, const ListCommand& cmd) {
  PluginScan scan = reg.scan();
  json out = {{"models", json::array()},
              {"backends", json::array()},
              {"methods", json::array()},
              {"shadowed", json::array()},
              {"problems", json::array()}};
  std::string text;
  for (const auto& info : scan.plugins) {
    json j = {{"name", info.name}, {"description", info.description}, {"path", info.path.string()}};
    const bool model = info.kind == PluginKind::model;
    // A plugin that fails to create its object (or throws anything) is a problem, not the end.
    try {
      model ? describe_model(reg, info, j, text) : describe_backend(reg, info, j, text);
      out[model ? "models" : "backends"].push_back(j);
    } catch (const std::exception& e) {
      scan.problems.push_back({info.path, e.what()});
    } catch (...) {
      scan.problems.push_back({info.path, "loading it threw something that is not an exception"});
    }
  }
  describe_methods(out, text);
  for (const auto& s : scan.shadowed) {
    out["shadowed"].push_back({{"kind", to_string(s.kind)},
                               {"name", s.name},
                               {"path", s.path.string()},
                               {"shadowed_by", s.shadowed_by.string()}});
    text += fmt::format("  shadowed {:<7} {:<18} {} (the one used is {})\n", to_string(s.kind), s.name,
                        printable(s.path.string()), printable(s.shadowed_by.string()));
  }
  for (const auto& p : scan.problems) {
    out["problems"].push_back({{"path", p.path.string()}, {"reason", p.reason}});
    text += fmt::format("  problem  {}: {}\n", printable(p.path.string()), printable(p.reason));
  }
  OutputSet output;
  if (cmd.json) {
    // Plugin text may not be valid UTF-8: replaced, not thrown on.
    output.append_stdout(out.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  } else {
    std::string dirs;
    for (const auto& d : reg.search_path()) dirs += (dirs.empty() ? "" : ":") + d.string();
    output.append_stdout("plugins on " + printable(dirs) + ":\n" + text);
  }
  output.commit();
  return 0;
}

}  // namespace sens::cli
