// sens python: sens._sens.propagate and propagate_batch.
//
// Both build the engine's Problem exactly as the CLI does (tf = t0 + tof, parameters in the
// model's order, options as KEY=VALUE strings), so that a result is bit for bit the CLI's, and run
// the engine with the GIL released. The arrays come back as a dict of numpy arrays; the package
// (python/sens/_results.py) wraps them.
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <limits>
#include <sens/batch.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/integrator/methods.hpp>

#include "bindings.hpp"

namespace sens::python {

namespace {

// xf and the derivatives the order asks for, keyed as in the CLI's JSON (result_format.cpp). A
// failed propagation may have none of them (the backends that do not integrate in the derivative
// scalar): xf is then None and the derivatives are left out.
template <class T>
void add_arrays(py::dict& d, const T& r, int n, int m, int q, int order) {
  d["xf"] = r.xf.empty() ? py::object(py::none()) : py::object(to_array(r.xf, {n}));
  if (order >= 1 && !r.stm.empty()) {
    d["stm"] = to_array(r.stm, {n, n});
    if (m > 0 && !r.dxf_du.empty()) d["dxf_du"] = to_array(r.dxf_du, {n, m});
    if (q > 0 && !r.dxf_dp.empty()) d["dxf_dp"] = to_array(r.dxf_dp, {n, q});
  }
  if (order == 2 && !r.stt.empty()) {
    d["stt"] = to_array(r.stt, {n, n, n});
    const int w = n + m + q;
    if (!r.d2xf_dz2.empty()) d["d2xf_dz2"] = to_array(r.d2xf_dz2, {n, w, w});
  }
}

ProblemSpec spec_from(int order, double rtol, double atol, std::string method, std::optional<long> max_steps,
                      std::vector<std::string> wrt, std::map<std::string, std::string> options) {
  return {order, rtol, atol, std::move(method), max_steps, std::move(wrt), std::move(options)};
}

void require_shape(const Array& a, const char* what, std::initializer_list<py::ssize_t> shape) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = a.shape(static_cast<py::ssize_t>(i)) == shape.begin()[i];
  if (!ok) {
    std::string want, got;
    for (auto s : shape) want += (want.empty() ? "" : ", ") + std::to_string(s);
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
    throw Error(ErrorKind::invalid_input, fmt::format("{} must have shape ({}{}), but has shape ({}{})", what, want,
                                                      shape.size() == 1 ? "," : "", got, a.ndim() == 1 ? "," : ""));
  }
}

py::dict propagate(const LoadedModel& model, const LoadedBackend& backend, const Array& x0, double t0, double tof,
                   int order, double rtol, double atol, std::string method, std::optional<long> max_steps,
                   const std::optional<Array>& params, const std::optional<Array>& controls,
                   std::vector<std::string> wrt, const std::optional<Array>& times,
                   std::map<std::string, std::string> options, bool record_mesh) {
  const Dynamics& d = *model.dynamics;
  Problem p = make_problem(
      spec_from(order, rtol, atol, std::move(method), max_steps, std::move(wrt), std::move(options)), t0, tof);
  p.x0 = to_vector(x0);
  p.params = params ? to_vector(*params) : default_parameters(d);
  if (controls) p.u = to_vector(*controls);
  if (times) p.times = to_vector(*times);
  p.record_mesh = record_mesh;
  SignalWatch watch;
  WatchMonitor monitor(watch);
  p.monitor = &monitor;
  Result r;
  {
    const py::gil_scoped_release release;
    r = sens::propagate(d, *backend.backend, p);
  }
  watch.rethrow_if_interrupted();
  return result_dict(r, p.wrt);
}

// Stacks the rows' arrays under a leading N axis; a row that did not compute one (a failure) is NaN
// there.
class Stack {
 public:
  Stack(std::vector<py::ssize_t> shape, std::size_t rows) {
    shape.insert(shape.begin(), static_cast<py::ssize_t>(rows));
    m_array = py::array_t<double>(shape);
    m_size = static_cast<std::size_t>(m_array.size()) / std::max<std::size_t>(rows, 1);
    std::fill(m_array.mutable_data(), m_array.mutable_data() + m_array.size(),
              std::numeric_limits<double>::quiet_NaN());
  }
  void set(std::size_t row, const std::vector<double>& v) {
    if (v.size() == m_size) std::copy(v.begin(), v.end(), m_array.mutable_data() + row * m_size);
  }
  [[nodiscard]] const py::array_t<double>& array() const { return m_array; }

 private:
  py::array_t<double> m_array;
  std::size_t m_size = 0;
};

template <class T>
py::array_t<T> column(const std::vector<Result>& rs, T (*get)(const Result&)) {
  py::array_t<T> a(static_cast<py::ssize_t>(rs.size()));
  T* out = a.mutable_data();
  for (std::size_t i = 0; i < rs.size(); ++i) out[i] = get(rs[i]);
  return a;
}

// The rows of a batch as Problems, every shape checked; tf is formed and checked row by row.
std::vector<Problem> batch_problems(const LoadedModel& model, const Array& x0, const Array& t0, const Array& tof,
                                    const ProblemSpec& spec, const std::optional<Array>& params,
                                    const std::optional<Array>& controls, const std::optional<Array>& times) {
  const Dynamics& d = *model.dynamics;
  const int n = d.state_dim(), m = d.control_dim();
  if (x0.ndim() != 2) {
    throw Error(
        ErrorKind::invalid_input,
        fmt::format("X0 must have shape (N, {}), one initial state of model '{}' per row, but has {} dimension{}", n,
                    d.name(), x0.ndim(), x0.ndim() == 1 ? "" : "s"));
  }
  const py::ssize_t rows = x0.shape(0);
  require_shape(x0, "X0", {rows, n});
  require_shape(t0, "t0", {rows});
  require_shape(tof, "tof", {rows});
  const auto specs = d.parameter_specs();
  if (params) require_shape(*params, "params", {rows, static_cast<py::ssize_t>(specs.size())});
  if (controls) require_shape(*controls, "controls", {rows, m});
  if (times && times->ndim() != 1) {
    throw Error(ErrorKind::invalid_input, fmt::format("times must be one-dimensional (the same output times for "
                                                      "every row), but has {} dimensions",
                                                      times->ndim()));
  }
  const std::vector<double> defaults = default_parameters(d);
  const std::vector<double> output_times = times ? to_vector(*times) : std::vector<double>{};
  std::vector<Problem> problems;
  problems.reserve(static_cast<std::size_t>(rows));
  for (py::ssize_t i = 0; i < rows; ++i) {
    Problem p = make_problem(spec, t0.data()[i], tof.data()[i], fmt::format("batch row {}: ", i));
    p.x0 = row_vector(x0, i);
    p.params = params ? row_vector(*params, i) : defaults;
    if (controls) p.u = row_vector(*controls, i);
    p.times = output_times;
    problems.push_back(std::move(p));
  }
  return problems;
}

// What propagate_batch checks before any work (every row, sens::validate), and the option keys, without
// the work.
void check_batch(const LoadedModel& model, const LoadedBackend& backend, const Array& x0, const Array& t0,
                 const Array& tof, int order, double rtol, double atol, std::string method,
                 std::optional<long> max_steps, const std::optional<Array>& params,
                 const std::optional<Array>& controls, std::vector<std::string> wrt, const std::optional<Array>& times,
                 std::map<std::string, std::string> options) {
  const ProblemSpec spec =
      spec_from(order, rtol, atol, std::move(method), max_steps, std::move(wrt), std::move(options));
  const std::vector<Problem> problems = batch_problems(model, x0, t0, tof, spec, params, controls, times);
  (void)OptionValues(*backend.backend, spec.options);  // unknown keys; values are read when it runs
  const py::gil_scoped_release release;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    try {
      sens::validate(*model.dynamics, *backend.backend, problems[i]);
    } catch (const Error& e) {
      throw Error(e.kind(), fmt::format("batch row {}: {}", i, e.what()));
    }
  }
}

py::dict propagate_batch(const LoadedModel& model, const LoadedBackend& backend, const Array& x0, const Array& t0,
                         const Array& tof, int order, double rtol, double atol, std::string method,
                         std::optional<long> max_steps, const std::optional<Array>& params,
                         const std::optional<Array>& controls, std::vector<std::string> wrt,
                         const std::optional<Array>& times, std::map<std::string, std::string> options, int threads) {
  const Dynamics& d = *model.dynamics;
  const int n = d.state_dim(), m = d.control_dim();
  if (threads < 0) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("threads must be 0 (every core) or a positive count, but {} was given", threads));
  }
  const ProblemSpec spec =
      spec_from(order, rtol, atol, std::move(method), max_steps, std::move(wrt), std::move(options));
  const std::vector<Problem> problems = batch_problems(model, x0, t0, tof, spec, params, controls, times);
  SignalWatch watch;
  BatchOptions bo;
  bo.threads = threads;
  bo.progress = [&watch](std::size_t, std::size_t) { return watch.check(); };
  std::vector<Result> results;
  const auto start = std::chrono::steady_clock::now();
  {
    const py::gil_scoped_release release;
    results = sens::propagate_batch(d, *backend.backend, problems, bo);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  watch.rethrow_if_interrupted();

  const std::size_t count = problems.size();
  const int q = static_cast<int>(spec.wrt.size());
  const int w = n + m + q;
  py::dict out;
  Stack xf({n}, count);
  std::optional<Stack> stm, dxf_du, dxf_dp, stt, d2xf_dz2;
  if (order >= 1) {
    stm.emplace(std::vector<py::ssize_t>{n, n}, count);
    if (m > 0) dxf_du.emplace(std::vector<py::ssize_t>{n, m}, count);
    if (q > 0) dxf_dp.emplace(std::vector<py::ssize_t>{n, q}, count);
  }
  if (order == 2) {
    stt.emplace(std::vector<py::ssize_t>{n, n, n}, count);
    if (m + q > 0) d2xf_dz2.emplace(std::vector<py::ssize_t>{n, w, w}, count);
  }
  py::list status, message, diagnostics;
  for (std::size_t i = 0; i < count; ++i) {
    const Result& r = results[i];
    xf.set(i, r.xf);
    if (stm) stm->set(i, r.stm);
    if (dxf_du) dxf_du->set(i, r.dxf_du);
    if (dxf_dp) dxf_dp->set(i, r.dxf_dp);
    if (stt) stt->set(i, r.stt);
    if (d2xf_dz2) d2xf_dz2->set(i, r.d2xf_dz2);
    status.append(to_string(r.status));
    message.append(r.message);
    diagnostics.append(py::cast(r.diagnostics));
  }
  out["xf"] = xf.array();
  if (stm) out["stm"] = stm->array();
  if (dxf_du) out["dxf_du"] = dxf_du->array();
  if (dxf_dp) out["dxf_dp"] = dxf_dp->array();
  if (stt) out["stt"] = stt->array();
  if (d2xf_dz2) out["d2xf_dz2"] = d2xf_dz2->array();
  // Outputs along the way: (N, T, ...) per quantity, NaN where a row stopped before a time.
  const std::size_t nt = problems.empty() ? 0 : problems.front().times.size();
  if (nt > 0) {
    py::dict outputs;
    const auto stack_outputs = [&](const char* key, std::vector<double> Output::*field,
                                   std::vector<py::ssize_t> shape) {
      std::size_t size = 1;
      for (auto s : shape) size *= static_cast<std::size_t>(s);
      shape.insert(shape.begin(), static_cast<py::ssize_t>(nt));
      Stack st(shape, count);
      std::vector<double> row(nt * size);
      for (std::size_t i = 0; i < count; ++i) {
        std::fill(row.begin(), row.end(), std::numeric_limits<double>::quiet_NaN());
        const auto& outs = results[i].outputs;
        for (std::size_t k = 0; k < std::min(nt, outs.size()); ++k) {
          const auto& v = outs[k].*field;
          if (v.size() == size) std::copy(v.begin(), v.end(), row.begin() + static_cast<std::ptrdiff_t>(k * size));
        }
        st.set(i, row);
      }
      outputs[key] = st.array();
    };
    stack_outputs("xf", &Output::xf, {n});
    if (stm) stack_outputs("stm", &Output::stm, {n, n});
    if (dxf_du) stack_outputs("dxf_du", &Output::dxf_du, {n, m});
    if (dxf_dp) stack_outputs("dxf_dp", &Output::dxf_dp, {n, q});
    if (stt) stack_outputs("stt", &Output::stt, {n, n, n});
    if (d2xf_dz2) stack_outputs("d2xf_dz2", &Output::d2xf_dz2, {n, w, w});
    outputs["t"] = to_array(problems.front().times, {static_cast<py::ssize_t>(nt)});
    out["outputs"] = outputs;
  }
  out["status"] = status;
  out["message"] = message;
  out["diagnostics"] = diagnostics;
  out["t_end"] = column<double>(results, [](const Result& r) { return r.t_end; });
  out["t0"] = column<double>(results, [](const Result& r) { return r.t0; });
  out["tf"] = column<double>(results, [](const Result& r) { return r.tf; });
  out["steps"] = column<long>(results, [](const Result& r) { return r.steps; });
  out["rejected_steps"] = column<long>(results, [](const Result& r) { return r.rejected_steps; });
  out["rhs_evaluations"] = column<long>(results, [](const Result& r) { return r.rhs_evaluations; });
  out["seconds"] = column<double>(results, [](const Result& r) { return r.seconds; });
  out["order"] = order;
  out["n"] = n;
  out["m"] = m;
  out["q"] = q;
  out["wrt"] = spec.wrt;
  out["wall_seconds"] = wall;
  return out;
}

}  // namespace

py::dict result_dict(const Result& r, const std::vector<std::string>& wrt) {
  py::dict d;
  d["status"] = to_string(r.status);
  d["message"] = r.message;
  d["t_end"] = r.t_end;
  d["t0"] = r.t0;
  d["tf"] = r.tf;
  d["order"] = r.order;
  d["n"] = r.n;
  d["m"] = r.m;
  d["q"] = r.q;
  d["wrt"] = wrt;
  add_arrays(d, r, r.n, r.m, r.q, r.order);
  py::list outputs;
  for (const Output& o : r.outputs) {
    py::dict od;
    od["t"] = o.t;
    add_arrays(od, o, r.n, r.m, r.q, r.order);
    outputs.append(od);
  }
  d["outputs"] = outputs;
  d["steps"] = r.steps;
  d["rejected_steps"] = r.rejected_steps;
  d["rhs_evaluations"] = r.rhs_evaluations;
  d["seconds"] = r.seconds;
  d["diagnostics"] = r.diagnostics;
  if (!r.mesh_t.empty()) {
    d["mesh_t"] = to_array(r.mesh_t, {static_cast<py::ssize_t>(r.mesh_t.size())});
    d["mesh_h"] = to_array(r.mesh_h, {static_cast<py::ssize_t>(r.mesh_h.size())});
  }
  return d;
}

void bind_propagation(py::module_& m) {
  m.def("propagate", &propagate, py::arg("model"), py::arg("backend"), py::arg("x0"), py::arg("t0"), py::arg("tof"),
        py::arg("order"), py::arg("rtol"), py::arg("atol"), py::arg("method"), py::arg("max_steps"), py::arg("params"),
        py::arg("controls"), py::arg("wrt"), py::arg("times"), py::arg("options"), py::arg("record_mesh"),
        "One propagation (sens::propagate), the GIL released; a dict of numpy arrays. Use sens.propagate.");
  m.def("propagate_batch", &propagate_batch, py::arg("model"), py::arg("backend"), py::arg("x0"), py::arg("t0"),
        py::arg("tof"), py::arg("order"), py::arg("rtol"), py::arg("atol"), py::arg("method"), py::arg("max_steps"),
        py::arg("params"), py::arg("controls"), py::arg("wrt"), py::arg("times"), py::arg("options"),
        py::arg("threads"),
        "Many propagations (sens::propagate_batch), the GIL released; a dict of stacked numpy arrays. Use "
        "sens.propagate_batch.");
  m.def("check_batch", &check_batch, py::arg("model"), py::arg("backend"), py::arg("x0"), py::arg("t0"), py::arg("tof"),
        py::arg("order"), py::arg("rtol"), py::arg("atol"), py::arg("method"), py::arg("max_steps"), py::arg("params"),
        py::arg("controls"), py::arg("wrt"), py::arg("times"), py::arg("options"),
        "The checks propagate_batch makes before any work (every row), without the work.");
  m.def(
      "methods", [] { return method_names(); }, "The names of the integration methods (the first is the default).");
  m.def(
      "final_time", [](double t0, double tof) { return final_time(t0, tof); }, py::arg("t0"), py::arg("tof"),
      "t0 + tof as the engine forms it, with its checks.");
}

}  // namespace sens::python
