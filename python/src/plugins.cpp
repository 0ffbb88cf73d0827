// sens python: loading plugins (sens.Model, sens.Backend) and listing what the registry finds.
//
// The registry is the CLI's: SENS_PLUGIN_PATH, then the build tree's plugin folder, then the
// install prefix's, read afresh at every call so that a change of SENS_PLUGIN_PATH is seen. A loaded
// object keeps its library loaded; pickling one (a Dask task) carries only its spec, and the
// receiving process loads the plugin again by that name or path.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <sens/error.hpp>

#include "bindings.hpp"

namespace sens::python {

namespace {

bool looks_like_path(const std::string& s) {
  return s.find('/') != std::string::npos || (s.size() >= 3 && s.compare(s.size() - 3, 3, ".so") == 0);
}

// What a pickled object is loaded back by: the name, or an absolute path (a worker's working folder
// may differ).
std::string spec_of(const std::string& name_or_path) {
  if (!looks_like_path(name_or_path)) return name_or_path;
  return std::filesystem::absolute(name_or_path).lexically_normal().string();
}

py::dict plugin_info_dict(const PluginInfo& info) {
  py::dict d;
  d["name"] = info.name;
  d["kind"] = to_string(info.kind);
  d["description"] = info.description;
  d["build_info"] = info.build_info;
  d["path"] = info.path.string();
  if (!info.shadowed_by.empty()) d["shadowed_by"] = info.shadowed_by.string();
  return d;
}

py::list parameter_list(const Dynamics& d) {
  py::list out;
  for (const ParamSpec& s : d.parameter_specs()) {
    py::dict p;
    p["name"] = s.name;
    p["default"] = s.default_value;
    p["unit"] = s.unit;
    p["description"] = s.description;
    p["min"] = s.range.min;
    p["max"] = s.range.max;
    p["min_open"] = s.range.min_open;
    p["max_open"] = s.range.max_open;
    out.append(p);
  }
  return out;
}

py::list option_list(const SensitivityBackend& b) {
  py::list out;
  for (const OptionSpec& o : b.options()) {
    py::dict d;
    d["name"] = o.name;
    d["default"] = o.default_value;
    d["description"] = o.description;
    out.append(d);
  }
  return out;
}

std::vector<std::string> names(int count, const std::function<std::string(int)>& name) {
  std::vector<std::string> out;
  for (int i = 0; i < count; ++i) out.push_back(name(i));
  return out;
}

// What the plugin file `path` declares, refused unless it is a plugin of `kind`.
PluginInfo inspect_plugin_of_kind(const std::filesystem::path& path, PluginKind kind) {
  PluginInfo info = inspect_plugin(path);
  if (info.kind != kind) {
    throw Error(ErrorKind::plugin,
                "'" + path.string() + "' is a " + to_string(info.kind) + " plugin, not a " + to_string(kind));
  }
  return info;
}

}  // namespace

LoadedModel load_model(const std::string& name_or_path) {
  const Registry reg;
  const auto path = reg.resolve(PluginKind::model, name_or_path);
  PluginInfo info = inspect_plugin_of_kind(path, PluginKind::model);
  return {reg.load_model(path.string()), spec_of(name_or_path), std::move(info)};
}

LoadedBackend load_backend(const std::string& name_or_path) {
  const Registry reg;
  const auto path = reg.resolve(PluginKind::backend, name_or_path);
  PluginInfo info = inspect_plugin_of_kind(path, PluginKind::backend);
  return {reg.load_backend(path.string()), spec_of(name_or_path), std::move(info)};
}

void bind_plugins(py::module_& m) {
  py::class_<LoadedModel>(m, "Model",
                          "A loaded model plugin (sens.load_model). Reuse it across calls; it keeps its library "
                          "loaded. Pickles by its spec (name or absolute path) and loads again on unpickling.")
      .def_property_readonly("name", [](const LoadedModel& l) { return std::string(l.dynamics->name()); })
      .def_readonly("spec", &LoadedModel::spec, "what it is loaded by: the plugin name or the absolute path")
      .def_property_readonly("path", [](const LoadedModel& l) { return l.info.path.string(); })
      .def_property_readonly("description", [](const LoadedModel& l) { return l.info.description; })
      .def_property_readonly("build_info", [](const LoadedModel& l) { return l.info.build_info; })
      .def_property_readonly("state_dim", [](const LoadedModel& l) { return l.dynamics->state_dim(); })
      .def_property_readonly("control_dim", [](const LoadedModel& l) { return l.dynamics->control_dim(); })
      .def_property_readonly("state_names",
                             [](const LoadedModel& l) {
                               return names(l.dynamics->state_dim(), [&](int i) { return l.dynamics->state_name(i); });
                             })
      .def_property_readonly("state_units",
                             [](const LoadedModel& l) {
                               return names(l.dynamics->state_dim(), [&](int i) { return l.dynamics->state_unit(i); });
                             })
      .def_property_readonly("control_names",
                             [](const LoadedModel& l) {
                               return names(l.dynamics->control_dim(),
                                            [&](int i) { return l.dynamics->control_name(i); });
                             })
      .def_property_readonly("control_units",
                             [](const LoadedModel& l) {
                               return names(l.dynamics->control_dim(),
                                            [&](int i) { return l.dynamics->control_unit(i); });
                             })
      .def_property_readonly(
          "params", [](const LoadedModel& l) { return parameter_list(*l.dynamics); },
          "the parameters in order: dicts of name, default, unit, description, min, max, min_open, max_open")
      .def_property_readonly("layout",
                             [](const LoadedModel& l) {
                               return l.dynamics->layout() == StateLayout::cartesian_mu ? "cartesian_mu" : "generic";
                             })
      .def_property_readonly("parameter_derivatives",
                             [](const LoadedModel& l) { return l.dynamics->parameter_derivatives(); })
      .def_property_readonly("output_names",
                             [](const LoadedModel& l) {
                               std::vector<std::string> out;
                               for (const char* s : l.dynamics->output_names()) out.emplace_back(s);
                               return out;
                             })
      .def("__repr__",
           [](const LoadedModel& l) {
             return "<sens.Model '" + std::string(l.dynamics->name()) +
                    "' n=" + std::to_string(l.dynamics->state_dim()) +
                    " m=" + std::to_string(l.dynamics->control_dim()) + " from " + l.info.path.string() + ">";
           })
      .def(py::pickle([](const LoadedModel& l) { return py::make_tuple(l.spec); },
                      [](const py::tuple& t) { return load_model(t[0].cast<std::string>()); }));

  py::class_<LoadedBackend>(m, "Backend",
                            "A loaded backend plugin (sens.load_backend). Reuse it across calls; it keeps its "
                            "library loaded. Pickles by its spec (name or absolute path).")
      .def_property_readonly("name", [](const LoadedBackend& l) { return std::string(l.backend->name()); })
      .def_readonly("spec", &LoadedBackend::spec, "what it is loaded by: the plugin name or the absolute path")
      .def_property_readonly("path", [](const LoadedBackend& l) { return l.info.path.string(); })
      .def_property_readonly("description", [](const LoadedBackend& l) { return l.backend->info().description; })
      .def_property_readonly("build_info", [](const LoadedBackend& l) { return l.info.build_info; })
      .def_property_readonly("orders", [](const LoadedBackend& l) { return l.backend->orders(); })
      .def_property_readonly("exact", [](const LoadedBackend& l) { return l.backend->exact(); })
      .def_property_readonly(
          "options", [](const LoadedBackend& l) { return option_list(*l.backend); },
          "the backend's options: dicts of name, default, description")
      .def_property_readonly(
          "parameters", [](const LoadedBackend& l) { return l.backend->info().parameters; },
          "whether it computes dxf_dp (wrt=...)")
      .def_property_readonly(
          "times", [](const LoadedBackend& l) { return l.backend->info().times; },
          "whether it gives outputs along the way (times=...)")
      .def(
          "computes", [](const LoadedBackend& l, int order) { return l.backend->computes(order); }, py::arg("order"))
      .def("__repr__",
           [](const LoadedBackend& l) {
             return "<sens.Backend '" + std::string(l.backend->name()) + "' from " + l.info.path.string() + ">";
           })
      .def(py::pickle([](const LoadedBackend& l) { return py::make_tuple(l.spec); },
                      [](const py::tuple& t) { return load_backend(t[0].cast<std::string>()); }));

  m.def("load_model", &load_model, py::arg("name_or_path"));
  m.def("load_backend", &load_backend, py::arg("name_or_path"));
  m.def(
      "scan",
      [] {
        const Registry reg;
        const PluginScan s = reg.scan();
        py::dict out;
        py::list path, plugins, shadowed, problems;
        for (const auto& p : reg.search_path()) path.append(p.string());
        for (const auto& p : s.plugins) plugins.append(plugin_info_dict(p));
        for (const auto& p : s.shadowed) shadowed.append(plugin_info_dict(p));
        for (const auto& p : s.problems) {
          py::dict d;
          d["path"] = p.path.string();
          d["reason"] = p.reason;
          problems.append(d);
        }
        out["search_path"] = path;
        out["plugins"] = plugins;
        out["shadowed"] = shadowed;
        out["problems"] = problems;
        return out;
      },
      "The registry's scan of the plugin search path (entries only; nothing is created).");
}

}  // namespace sens::python
