// sens python: the compiled module sens._sens. The package sens (python/sens/__init__.py) is the
// API; this module is what it calls.
#include <pybind11/stl.h>

#include <cmath>
#include <numbers>
#include <sens/elements.hpp>
#include <sens/version.hpp>

#include "bindings.hpp"

PYBIND11_MODULE(_sens, m) {
  namespace py = pybind11;
  using namespace sens::python;
  m.doc() = "sens compiled core (pybind11); use the package `sens`.";
  m.attr("__version__") = SENS_VERSION_STRING;
  m.attr("abi_version") = SENS_ABI_VERSION;
  py::dict build_info;
  build_info["install_prefix"] = SENS_PYTHON_INSTALL_PREFIX;
  build_info["build_dir"] = SENS_PYTHON_BUILD_DIR;
  build_info["python_install_dir"] = SENS_PYTHON_SITE_DIR;
  m.attr("build_info") = build_info;
  bind_errors(m);
  bind_plugins(m);
  bind_propagation(m);
  bind_validation(m);
  bind_uncertainty(m);
#ifdef SENS_PYTHON_WITH_OCP
  bind_ocp(m);
  m.attr("have_ocp") = true;
#else
  m.attr("have_ocp") = false;
#endif
  m.def(
      "elements_to_cartesian",
      [](double a, double e, double i, double raan, double argp, double nu, double mu, bool degrees) {
        // Degrees are converted as the CLI's --elements does (cli_input.cpp), for the same bits.
        const double k = degrees ? std::numbers::pi / 180.0 : 1.0;
        const sens::OrbitalElements el{
            a, e, degrees ? i * k : i, degrees ? raan * k : raan, degrees ? argp * k : argp, degrees ? nu * k : nu};
        const auto x = sens::elements_to_cartesian(el, mu);
        return std::vector<double>(x.begin(), x.end());
      },
      py::arg("a"), py::arg("e"), py::arg("i"), py::arg("raan"), py::arg("argp"), py::arg("nu"), py::arg("mu"),
      py::arg("degrees"));
}
