// sens python: numpy arrays <-> the engine's flat vectors, the Problem's shared fields, and the
// watch that lets Ctrl-C stop a propagation.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sens/error.hpp>
#include <sens/integrator/methods.hpp>

#include "bindings.hpp"

namespace sens::python {

double final_time(double t0, double tof, const std::string& what) {
  if (!std::isfinite(t0)) {
    throw Error(ErrorKind::invalid_input, fmt::format("{}t0 must be finite, but a value of {} was given", what, t0));
  }
  if (!std::isfinite(tof)) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("{}tof must be a finite time of flight, but a value of {} was given", what, tof));
  }
  const double tf = t0 + tof;  // as the CLI forms it, so that both propagate to the same tf
  if (!std::isfinite(tf)) {
    throw Error(ErrorKind::invalid_input, fmt::format("{}t0 = {} plus tof = {} overflows ({})", what, t0, tof, tf));
  }
  if (tof != 0.0 && tf == t0) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("{}tof = {} is below the resolution of t0 = {}: t0 + tof == t0 in double precision (the "
                            "doubles near t0 are {} apart); shift the time origin or lengthen the time of flight",
                            what, tof, t0, std::nextafter(std::abs(t0), INFINITY) - std::abs(t0)));
  }
  return tf;
}

Problem make_problem(const ProblemSpec& spec, double t0, double tof, const std::string& what) {
  Problem p;
  p.t0 = t0;
  p.tf = final_time(t0, tof, what);
  p.order = spec.order;
  p.integrator.rtol = spec.rtol;
  p.integrator.atol = spec.atol;
  if (const auto m = method_from_string(spec.method)) {
    p.integrator.method = *m;
  } else {
    throw Error(ErrorKind::invalid_input,
                fmt::format("method must be one of {}, but '{}' was given", method_names_text(), spec.method));
  }
  if (spec.max_steps) {
    if (*spec.max_steps < 1) {
      throw Error(ErrorKind::invalid_input,
                  fmt::format("max_steps must be a positive integer, but {} was given", *spec.max_steps));
    }
    p.integrator.max_steps = *spec.max_steps;
  }
  p.wrt = spec.wrt;
  p.options = spec.options;
  return p;
}

py::array_t<double> to_array(const std::vector<double>& v, std::vector<py::ssize_t> shape) {
  py::array_t<double> a(shape);
  if (a.size() != static_cast<py::ssize_t>(v.size())) {
    throw Error(ErrorKind::plugin, fmt::format("a result array has {} values where its shape needs {}", v.size(),
                                               static_cast<long>(a.size())));
  }
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

std::vector<double> to_vector(const Array& a) { return {a.data(), a.data() + a.size()}; }

std::vector<double> row_vector(const Array& a, py::ssize_t row) {
  const py::ssize_t k = a.ndim() == 2 ? a.shape(1) : 0;
  const double* begin = a.data() + row * k;
  return {begin, begin + k};
}

SignalWatch::SignalWatch() : m_thread(std::this_thread::get_id()), m_next(std::chrono::steady_clock::now()) {}

bool SignalWatch::check() {
  if (m_interrupted) return false;
  if (std::this_thread::get_id() != m_thread) return true;
  const auto now = std::chrono::steady_clock::now();
  if (now < m_next) return true;
  m_next = now + std::chrono::milliseconds(50);
  const py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) m_interrupted = true;  // the handler's exception stays pending
  return !m_interrupted;
}

void SignalWatch::rethrow_if_interrupted() const {
  if (m_interrupted && PyErr_Occurred()) throw py::error_already_set();
}

}  // namespace sens::python
