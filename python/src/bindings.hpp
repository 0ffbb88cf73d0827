// sens python: what the pieces of the compiled module sens._sens share.
//
// The module is thin: numpy arrays in, the engine's Problem, sens::propagate / propagate_batch /
// validate_backends / propagate_uncertainty with the GIL released, numpy arrays out. The Python package around it
// (python/sens/) checks shapes and dtypes, names the arguments in its messages, and wraps the
// dictionaries returned here into result objects.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sens/backend.hpp>
#include <sens/dynamics.hpp>
#include <sens/plugin/registry.hpp>
#include <sens/problem.hpp>
#include <string>
#include <thread>
#include <vector>

namespace sens::python {

namespace py = pybind11;

// A float64 array as the package hands it over (C order; pybind11 converts what it must).
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A loaded model plugin and what it was loaded from. `spec` is what a Dask worker loads it by: the
// plugin name, or the absolute path when it was loaded from a file.
struct LoadedModel {
  std::shared_ptr<const Dynamics> dynamics;
  std::string spec;
  PluginInfo info;
};

struct LoadedBackend {
  std::shared_ptr<const SensitivityBackend> backend;
  std::string spec;
  PluginInfo info;
};

[[nodiscard]] LoadedModel load_model(const std::string& name_or_path);
[[nodiscard]] LoadedBackend load_backend(const std::string& name_or_path);

// The problem fields that single and batch propagations share, one row of them.
struct ProblemSpec {
  int order = 1;
  double rtol = 1e-14, atol = 1e-14;
  std::string method = "rk87";  // sens::method_from_string names (make_problem checks it)
  std::optional<long> max_steps;
  std::vector<std::string> wrt;
  std::map<std::string, std::string> options;
};

// t0 + tof as the CLI forms it (cli_input.cpp): Error(invalid_input) when it overflows or when a
// nonzero tof is below the resolution of t0. `what` prefixes the message ("row 3: ").
[[nodiscard]] double final_time(double t0, double tof, const std::string& what = {});

// A Problem from the shared fields (x0, u, params, times filled by the caller).
[[nodiscard]] Problem make_problem(const ProblemSpec& spec, double t0, double tof, const std::string& what = {});

// Flat doubles as an array of the given shape (a copy).
[[nodiscard]] py::array_t<double> to_array(const std::vector<double>& v, std::vector<py::ssize_t> shape);
// An array's values, row-major.
[[nodiscard]] std::vector<double> to_vector(const Array& a);
// Row `row` of an (N, k) array.
[[nodiscard]] std::vector<double> row_vector(const Array& a, py::ssize_t row);

// Watches a propagation from the calling thread: every 50 ms it takes the GIL and runs Python's
// signal handlers, so that Ctrl-C stops a long propagation. A handler that raises (KeyboardInterrupt)
// stops the run and leaves its exception pending; rethrow_if_interrupted() raises it once the GIL is
// back. Calls from other threads (a backend's workers) are ignored.
class SignalWatch {
 public:
  SignalWatch();
  bool check();
  [[nodiscard]] bool interrupted() const noexcept { return m_interrupted; }
  // With the GIL held: throws py::error_already_set when a handler raised.
  void rethrow_if_interrupted() const;

 private:
  std::thread::id m_thread;
  std::chrono::steady_clock::time_point m_next;
  bool m_interrupted = false;
};

// The engine's Monitor over a SignalWatch: a single propagation stops when Ctrl-C is pressed.
class WatchMonitor final : public Monitor {
 public:
  explicit WatchMonitor(SignalWatch& watch) : m_watch(watch) {}
  bool progress(double, double, double, long) override { return m_watch.check(); }

 private:
  SignalWatch& m_watch;
};

// A Result as the dict the package wraps into sens.Result (the keys of the CLI's JSON); `wrt` as
// the Problem had it.
[[nodiscard]] py::dict result_dict(const Result& r, const std::vector<std::string>& wrt);

void bind_errors(py::module_& m);
void bind_plugins(py::module_& m);
void bind_propagation(py::module_& m);
void bind_validation(py::module_& m);
void bind_uncertainty(py::module_& m);
#ifdef SENS_PYTHON_WITH_OCP
void bind_ocp(py::module_& m);
#endif

}  // namespace sens::python
