#include "result_format.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "terminal_text.hpp"

namespace sens::cli {

nlohmann::json result_json(const std::string& model, const std::string& backend, const std::vector<double>& x0,
                           const Result& r) {
  nlohmann::json j;
  j["model"] = model;
  j["backend"] = backend;
  j["order"] = r.order;
  j["t0"] = r.t0;
  j["tf"] = r.tf;
  j["x0"] = x0;
  j["xf"] = r.xf;
  const int n = r.n;
  if (r.order >= 1) {
    nlohmann::json stm = nlohmann::json::array();
    for (int i = 0; i < n; ++i) stm.push_back(std::vector<double>(r.stm.begin() + i * n, r.stm.begin() + (i + 1) * n));
    j["stm"] = stm;
    if (r.m > 0 && !r.dxf_du.empty()) {
      nlohmann::json du = nlohmann::json::array();
      for (int i = 0; i < n; ++i)
        du.push_back(std::vector<double>(r.dxf_du.begin() + i * r.m, r.dxf_du.begin() + (i + 1) * r.m));
      j["dxf_du"] = du;
    }
  }
  if (r.order == 2) {
    nlohmann::json stt = nlohmann::json::array();
    for (int i = 0; i < n; ++i) {
      nlohmann::json rows = nlohmann::json::array();
      for (int a = 0; a < n; ++a) {
        const auto b = r.stt.begin() + (static_cast<std::ptrdiff_t>(i) * n + a) * n;
        rows.push_back(std::vector<double>(b, b + n));
      }
      stt.push_back(rows);
    }
    j["stt"] = stt;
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
  }
  if (r.order == 2) {
    double mx = 0.0;
    for (double v : r.stt) mx = std::max(mx, std::abs(v));
    s += fmt::format("stt: {} x {} x {} (max |entry| {:.6e}; use --json for all entries)\n", n, n, n, mx);
  }
  for (const auto& d : r.diagnostics) s += "note: " + printable(d) + "\n";
  return s;
}

}  // namespace sens::cli
