#include "result_format.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <sens/error.hpp>

#include "terminal_text.hpp"

namespace sens::cli {

namespace {

// Row-major rows x cols as an array of rows.
nlohmann::json matrix_json(const std::vector<double>& v, int rows, int cols) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < rows; ++i)
    out.push_back(std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(i) * cols,
                                      v.begin() + static_cast<std::ptrdiff_t>(i + 1) * cols));
  return out;
}

// a x b x b as t[i][j][k].
nlohmann::json tensor_json(const std::vector<double>& v, int a, int b) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < a; ++i) {
    const std::vector<double> slab(v.begin() + static_cast<std::ptrdiff_t>(i) * b * b,
                                   v.begin() + static_cast<std::ptrdiff_t>(i + 1) * b * b);
    out.push_back(matrix_json(slab, b, b));
  }
  return out;
}

// xf and the derivatives of the order asked for, from a Result or one of its Outputs.
template <class T>
void add_derivatives(nlohmann::json& j, const T& r, int n, int m, int q, int order) {
  j["xf"] = r.xf;
  if (order >= 1 && !r.stm.empty()) {
    j["stm"] = matrix_json(r.stm, n, n);
    if (m > 0 && !r.dxf_du.empty()) j["dxf_du"] = matrix_json(r.dxf_du, n, m);
    if (q > 0 && !r.dxf_dp.empty()) j["dxf_dp"] = matrix_json(r.dxf_dp, n, q);
  }
  if (order == 2 && !r.stt.empty()) {
    j["stt"] = tensor_json(r.stt, n, n);
    if (!r.d2xf_dz2.empty()) j["d2xf_dz2"] = tensor_json(r.d2xf_dz2, n, n + m + q);
  }
}

}  // namespace

nlohmann::json result_json(const std::string& model, const std::string& backend, const std::vector<double>& x0,
                           const Result& r, const std::vector<std::string>& wrt) {
  nlohmann::json j;
  j["model"] = model;
  j["backend"] = backend;
  j["order"] = r.order;
  j["status"] = to_string(r.status);
  if (!r.ok()) {
    j["message"] = r.message;
    j["t_end"] = r.t_end;
  }
  j["t0"] = r.t0;
  j["tf"] = r.tf;
  j["x0"] = x0;
  if (!wrt.empty()) j["wrt"] = wrt;
  add_derivatives(j, r, r.n, r.m, r.q, r.order);
  if (!r.outputs.empty()) {
    nlohmann::json outs = nlohmann::json::array();
    for (const Output& o : r.outputs) {
      nlohmann::json jo;
      jo["t"] = o.t;
      add_derivatives(jo, o, r.n, r.m, r.q, r.order);
      outs.push_back(jo);
    }
    j["outputs"] = outs;
  }
  j["steps"] = r.steps;
  j["rejected_steps"] = r.rejected_steps;
  j["rhs_evaluations"] = r.rhs_evaluations;
  j["seconds"] = r.seconds;
  if (!r.diagnostics.empty()) j["diagnostics"] = r.diagnostics;
  return j;
}

std::string json_text(const nlohmann::json& j, int indent) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string summary_text(const std::string& model, const std::string& backend, const Result& r) {
  std::string s = fmt::format("model {}  backend {}  order {}\n", model, backend, r.order);
  s += fmt::format("t0 = {:.17g}  tf = {:.17g}  steps = {} (rejected {})  rhs evaluations = {}  seconds = {:.6f}\n",
                   r.t0, r.tf, r.steps, r.rejected_steps, r.rhs_evaluations, r.seconds);
  s += "xf:";
  for (double v : r.xf) s += fmt::format(" {:.17g}", v);
  s += "\n";
  const int n = r.n;
  if (r.order >= 1) {
    s += "stm (dxf/dx0):\n";
    for (int i = 0; i < n; ++i) {
      s += " ";
      for (int j = 0; j < n; ++j) s += fmt::format(" {:24.16e}", r.stm[i * n + j]);
      s += "\n";
    }
    if (r.m > 0 && !r.dxf_du.empty()) {
      s += "dxf/du:\n";
      for (int i = 0; i < n; ++i) {
        s += " ";
        for (int j = 0; j < r.m; ++j) s += fmt::format(" {:24.16e}", r.dxf_du[i * r.m + j]);
        s += "\n";
      }
    }
    if (r.q > 0 && !r.dxf_dp.empty()) {
      s += "dxf/dp:\n";
      for (int i = 0; i < n; ++i) {
        s += " ";
        for (int j = 0; j < r.q; ++j) s += fmt::format(" {:24.16e}", r.dxf_dp[i * r.q + j]);
        s += "\n";
      }
    }
  }
  if (r.order == 2) {
    double mx = 0.0;
    for (double v : r.stt) mx = std::max(mx, std::abs(v));
    s += fmt::format("stt: {} x {} x {} (max |entry| {:.6e}; use --json for all entries)\n", n, n, n, mx);
  }
  if (!r.outputs.empty())
    s += fmt::format("outputs at {} times along the way (use --json for them)\n", r.outputs.size());
  for (const auto& d : r.diagnostics) s += "note: " + printable(d) + "\n";
  return s;
}

}  // namespace sens::cli
