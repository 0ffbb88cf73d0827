// sens python: sens.ocp.solve, the optimal-control problems of ocp/ (flipped Radau + IPOPT), as
// `sens ocp solve` runs them (apps/sens/ocp_command.cpp), with the solution as numpy arrays.
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <sens/error.hpp>
#include <sens/ocp/problems.hpp>
#include <sens/ocp/solver.hpp>

#include "bindings.hpp"

namespace sens::python {

namespace {

using ocp::OcpSolution;

py::array_t<double> rows_of(const std::vector<double>& v, int cols) {
  if (cols <= 0 || v.empty()) return to_array({}, {0, std::max(cols, 0)});
  return to_array(v, {static_cast<py::ssize_t>(v.size()) / cols, cols});
}

// A solution and the discrepancy check; the C++ object is kept for warm starts.
struct Solved {
  OcpSolution solution;
  ocp::Discrepancy discrepancy;
  std::vector<std::string> state_names, control_names;
  std::string report_name;
};

Solved solve(const std::string& problem, int nodes, bool heating_limit, const std::string& jacobian,
             const std::string& hessian, const std::map<std::string, std::string>& ipopt, const Solved* warm_start,
             bool warm_start_multipliers) {
  if (problem != "shuttle" && problem != "orbit_raising") {
    throw Error(ErrorKind::invalid_input,
                "problem: unknown problem '" + problem + "'; accepted: shuttle, orbit_raising");
  }
  if (nodes < 3) {
    throw Error(ErrorKind::invalid_input, fmt::format("nodes must be >= 3, but a value of {} was given", nodes));
  }
  ocp::SolveOptions opt;
  opt.jacobian = ocp::parse_jacobian_scheme(jacobian);
  opt.hessian = ocp::parse_hessian_mode(hessian);
  opt.warm_start_multipliers = warm_start_multipliers;
  for (const auto& [k, v] : ipopt) opt.ipopt.emplace_back(k, v);
  if (warm_start) opt.warm_start = &warm_start->solution;
  const Registry registry;
  const ocp::OcpProblem p = ocp::make_problem(registry, problem, heating_limit);
  Solved out;
  {
    const py::gil_scoped_release release;
    out.solution = ocp::solve(p, nodes, opt);
    if (!out.solution.states.empty()) out.discrepancy = ocp::discrepancy(p, out.solution);
  }
  out.state_names = p.state_names;
  out.control_names = p.control_names;
  out.report_name = p.report_name;
  return out;
}

}  // namespace

void bind_ocp(py::module_& m) {
  py::class_<Solved>(m, "OcpSolution", "A solution of sens.ocp.solve (arrays at the nodes; see docs/ocp.md).")
      .def_property_readonly("problem", [](const Solved& s) { return s.solution.problem; })
      .def_property_readonly("status", [](const Solved& s) { return s.solution.status; })
      .def_property_readonly("converged", [](const Solved& s) { return s.solution.converged; })
      .def_property_readonly("nodes", [](const Solved& s) { return s.solution.nodes; })
      .def_property_readonly("t0", [](const Solved& s) { return s.solution.t0; })
      .def_property_readonly("tf", [](const Solved& s) { return s.solution.tf; })
      .def_property_readonly(
          "objective", [](const Solved& s) { return s.solution.objective; },
          "the problem's reported objective (shuttle: final latitude in degrees; orbit_raising: "
          "final specific energy)")
      .def_property_readonly("objective_name", [](const Solved& s) { return s.report_name; })
      .def_property_readonly("cost", [](const Solved& s) { return s.solution.cost; })
      .def_property_readonly("iterations", [](const Solved& s) { return s.solution.iterations; })
      .def_property_readonly("cpu_seconds", [](const Solved& s) { return s.solution.cpu_seconds; })
      .def_property_readonly("wall_seconds", [](const Solved& s) { return s.solution.wall_seconds; })
      .def_property_readonly("jacobian", [](const Solved& s) { return s.solution.jacobian; })
      .def_property_readonly("hessian", [](const Solved& s) { return s.solution.hessian; })
      .def_property_readonly("state_names", [](const Solved& s) { return s.state_names; })
      .def_property_readonly("control_names", [](const Solved& s) { return s.control_names; })
      .def_property_readonly(
          "tau", [](const Solved& s) { return rows_of(s.solution.tau, 1).attr("ravel")(); },
          "the n + 1 pseudospectral times in [-1, 1]")
      .def_property_readonly(
          "t", [](const Solved& s) { return rows_of(s.solution.t, 1).attr("ravel")(); }, "the n + 1 node times")
      .def_property_readonly(
          "states", [](const Solved& s) { return rows_of(s.solution.states, s.solution.state_dim); },
          "(n + 1, state_dim)")
      .def_property_readonly(
          "controls", [](const Solved& s) { return rows_of(s.solution.controls, s.solution.control_dim); },
          "(n + 1, control_dim); row 0 extrapolated")
      .def_property_readonly(
          "costates", [](const Solved& s) { return rows_of(s.solution.costates, s.solution.state_dim); },
          "(n + 1, state_dim); row 0 extrapolated")
      .def_property_readonly(
          "discrepancy_mean",
          [](const Solved& s) { return to_array(s.discrepancy.mean, {py::ssize_t(s.discrepancy.mean.size())}); },
          "per state: the mean of |x_prop(t_i) - X_i| over the nodes (RK8(7)13M of the interpolated controls)")
      .def_property_readonly(
          "discrepancy_max",
          [](const Solved& s) { return to_array(s.discrepancy.max, {py::ssize_t(s.discrepancy.max.size())}); })
      .def("__repr__", [](const Solved& s) {
        return fmt::format("<sens.ocp.OcpSolution {} nodes={} status='{}' objective={:.10g}>", s.solution.problem,
                           s.solution.nodes, s.solution.status, s.solution.objective);
      });
  m.def("ocp_solve", &solve, py::arg("problem"), py::arg("nodes"), py::arg("heating_limit"), py::arg("jacobian"),
        py::arg("hessian"), py::arg("ipopt"), py::arg("warm_start"), py::arg("warm_start_multipliers"),
        "sens::ocp::solve, the GIL released. Use sens.ocp.solve.");
}

}  // namespace sens::python
