// sens python: sens._sens.validate, the comparison of validation.hpp as data.
#include <pybind11/stl.h>

#include <sens/validation.hpp>

#include "bindings.hpp"

namespace sens::python {

namespace {

py::object optional_value(const std::optional<double>& v) { return v ? py::cast(*v) : py::none(); }

std::vector<std::string> quantity_names(const std::vector<Quantity>& qs) {
  std::vector<std::string> out;
  for (Quantity q : qs) out.emplace_back(to_string(q));
  return out;
}

const char* status_name(ValidationStatus s) {
  // to_string() spells a mismatch in capitals for the CLI's table; data keeps one case.
  return s == ValidationStatus::mismatch ? "mismatch" : to_string(s);
}

py::dict validate(const LoadedModel& model, const std::vector<LoadedBackend>& backends, const Array& x0, double t0,
                  double tof, int order, double rtol, double atol, std::string method, std::optional<long> max_steps,
                  const std::optional<Array>& params, const std::optional<Array>& controls,
                  std::map<std::string, std::string> options, double tolerance, bool skip_unavailable) {
  const Dynamics& d = *model.dynamics;
  Problem p = make_problem({order, rtol, atol, std::move(method), max_steps, {}, std::move(options)}, t0, tof);
  p.x0 = to_vector(x0);
  p.params = params ? to_vector(*params) : default_parameters(d);
  if (controls) p.u = to_vector(*controls);
  std::vector<std::shared_ptr<const SensitivityBackend>> list;
  for (const auto& b : backends) list.push_back(b.backend);
  ValidationOptions vo;
  vo.tolerance = tolerance;
  vo.skip_unavailable = skip_unavailable;
  ValidationReport report;
  {
    const py::gil_scoped_release release;
    report = validate_backends(d, list, p, vo);
  }
  py::list rows;
  for (const auto& row : report.backends) {
    py::dict r;
    r["backend"] = row.backend;
    r["status"] = status_name(row.status);
    r["exact"] = row.exact;
    r["pass"] = row.pass;
    r["order"] = row.order >= 0 ? py::cast(row.order) : py::none();
    r["seconds"] = row.order >= 0 ? py::cast(row.seconds) : py::none();
    r["steps"] = row.order >= 0 ? py::cast(row.steps) : py::none();
    r["xf"] = optional_value(row.xf);
    r["stm"] = optional_value(row.stm);
    r["stt"] = optional_value(row.stt);
    r["dxf_du"] = optional_value(row.dxf_du);
    r["compared"] = quantity_names(row.compared);
    r["beyond_tolerance"] = quantity_names(row.beyond_tolerance);
    r["message"] = row.message;
    r["lineage"] = row.lineage;
    rows.append(r);
  }
  py::dict out;
  out["model"] = report.model;
  out["order"] = report.order;
  out["tolerance"] = report.tolerance;
  out["reference"] = report.reference ? py::cast(*report.reference) : py::none();
  out["reference_note"] = report.reference_note;
  out["backends"] = rows;
  out["pass"] = report.pass;
  return out;
}

}  // namespace

void bind_validation(py::module_& m) {
  m.def("validate", &validate, py::arg("model"), py::arg("backends"), py::arg("x0"), py::arg("t0"), py::arg("tof"),
        py::arg("order"), py::arg("rtol"), py::arg("atol"), py::arg("method"), py::arg("max_steps"), py::arg("params"),
        py::arg("controls"), py::arg("options"), py::arg("tolerance"), py::arg("skip_unavailable"),
        "Several backends on one problem compared with a reference (sens::validate_backends). Use sens.validate.");
}

}  // namespace sens::python
