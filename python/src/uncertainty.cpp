// sens python: sens._sens.uncertainty, sens::propagate_uncertainty (core/include/sens/uncertainty.hpp).
//
// The mean is propagated as sens.propagate propagates x0 (the same Problem, so `nominal` is bit for
// bit sens.propagate's result), its STM (and STT) map the covariance to first (and second) order,
// and with monte_carlo > 0 the engine draws that many states and propagates them as one batch.
// Every check of the covariance (shape, finite, symmetric, positive definite) is the engine's, with
// its message. The GIL is released while it runs; Ctrl-C stops the mean's propagation and the batch.
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <sens/error.hpp>
#include <sens/uncertainty.hpp>

#include "bindings.hpp"

namespace sens::python {

namespace {

// A (rows, cols) C-ordered array as an Eigen matrix (entry (i, j) is a[i, j]).
Eigen::MatrixXd to_matrix(const Array& a) {
  if (a.ndim() != 2) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("covariance must be a two-dimensional array, but has {} dimensions", a.ndim()));
  }
  const auto rows = static_cast<Eigen::Index>(a.shape(0));
  const auto cols = static_cast<Eigen::Index>(a.shape(1));
  Eigen::MatrixXd out(rows, cols);
  const double* data = a.data();
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index j = 0; j < cols; ++j) out(i, j) = data[i * cols + j];
  }
  return out;
}

py::array_t<double> vector_array(const Eigen::VectorXd& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

// Row-major, as numpy indexes it: a[i, j] is m(i, j).
py::array_t<double> matrix_array(const Eigen::MatrixXd& m) {
  py::array_t<double> a(
      std::vector<py::ssize_t>{static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  double* out = a.mutable_data();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) out[i * m.cols() + j] = m(i, j);
  }
  return a;
}

// mean and covariance of a Gaussian, None for one the run did not compute (empty).
void add_gaussian(py::dict& d, const char* prefix, const Gaussian& g) {
  const bool empty = g.mean.size() == 0;
  d[py::str(fmt::format("{}_mean", prefix))] = empty ? py::object(py::none()) : py::object(vector_array(g.mean));
  d[py::str(fmt::format("{}_covariance", prefix))] =
      empty ? py::object(py::none()) : py::object(matrix_array(g.covariance));
}

py::dict uncertainty(const LoadedModel& model, const LoadedBackend& backend, const Array& x0, double t0, double tof,
                     int order, double rtol, double atol, std::string method, std::optional<long> max_steps,
                     const std::optional<Array>& params, const std::optional<Array>& controls,
                     std::map<std::string, std::string> options, const Array& covariance, std::size_t monte_carlo,
                     std::uint64_t seed, int threads, const std::optional<LoadedBackend>& sampler, bool keep_samples) {
  const Dynamics& d = *model.dynamics;
  if (threads < 0) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("threads must be 0 (every core) or a positive count, but {} was given", threads));
  }
  Problem p =
      make_problem(ProblemSpec{order, rtol, atol, std::move(method), max_steps, {}, std::move(options)}, t0, tof);
  p.x0 = to_vector(x0);
  p.params = params ? to_vector(*params) : default_parameters(d);
  if (controls) p.u = to_vector(*controls);
  const Eigen::MatrixXd p0 = to_matrix(covariance);

  SignalWatch watch;
  WatchMonitor monitor(watch);
  p.monitor = &monitor;  // the mean's propagation; the engine clears it in the samples' rows
  UncertaintyOptions uo;
  uo.monte_carlo = monte_carlo;
  uo.seed = seed;
  uo.sampler = sampler ? sampler->backend.get() : nullptr;
  uo.batch.threads = threads;
  uo.batch.progress = [&watch](std::size_t, std::size_t) { return watch.check(); };
  uo.keep_samples = keep_samples;
  UncertaintyResult r;
  try {
    const py::gil_scoped_release release;
    r = propagate_uncertainty(d, *backend.backend, p, p0, uo);
  } catch (const Error&) {
    watch.rethrow_if_interrupted();  // a cancellation by Ctrl-C is the KeyboardInterrupt
    throw;
  }
  watch.rethrow_if_interrupted();

  py::dict out;
  out["nominal"] = result_dict(r.nominal, p.wrt);
  add_gaussian(out, "first", r.first);
  add_gaussian(out, "second", r.second);
  add_gaussian(out, "monte_carlo", r.monte_carlo);
  out["samples"] = r.samples;
  out["failed"] = r.failed;
  if (r.samples_xf.empty()) {
    out["samples_xf"] = py::none();
  } else {
    const auto n = static_cast<py::ssize_t>(d.state_dim());
    py::array_t<double> xf(std::vector<py::ssize_t>{static_cast<py::ssize_t>(r.samples_xf.size()), n});
    double* dst = xf.mutable_data();
    for (const Eigen::VectorXd& s : r.samples_xf) dst = std::copy(s.data(), s.data() + s.size(), dst);
    out["samples_xf"] = xf;
  }
  return out;
}

}  // namespace

void bind_uncertainty(py::module_& m) {
  m.def("uncertainty", &uncertainty, py::arg("model"), py::arg("backend"), py::arg("x0"), py::arg("t0"), py::arg("tof"),
        py::arg("order"), py::arg("rtol"), py::arg("atol"), py::arg("method"), py::arg("max_steps"), py::arg("params"),
        py::arg("controls"), py::arg("options"), py::arg("covariance"), py::arg("monte_carlo"), py::arg("seed"),
        py::arg("threads"), py::arg("sampler"), py::arg("keep_samples"),
        "A Gaussian mapped through a propagation (sens::propagate_uncertainty), the GIL released; a dict of numpy "
        "arrays. Use sens.uncertainty.");
}

}  // namespace sens::python
