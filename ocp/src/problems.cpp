#include <cmath>
#include <numbers>
#include <sens/error.hpp>
#include <sens/ocp/problems.hpp>
#include <sens/plugin/registry.hpp>
#include <string>

SENS_BEGIN_NAMESPACE
namespace ocp {

namespace {

constexpr double deg = std::numbers::pi / 180.0;

double default_parameter(const Dynamics& d, std::string_view name) {
  return d.parameter_specs()[static_cast<std::size_t>(parameter_index(d, name))].default_value;
}

int output_index(const Dynamics& d, std::string_view name) {
  const auto names = d.output_names();
  std::string have;
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (name == names[k]) return static_cast<int>(k);
    have += (k ? ", " : "") + std::string(names[k]);
  }
  throw Error(ErrorKind::not_found, "model '" + std::string(d.name()) + "' has no output '" + std::string(name) +
                                        "'; its outputs are: " + (have.empty() ? std::string("(none)") : have));
}

void expect_dims(const Dynamics& d, int ns, int nc) {
  if (d.state_dim() != ns || d.control_dim() != nc) {
    throw Error(ErrorKind::invalid_input, "model '" + std::string(d.name()) + "' has " + std::to_string(d.state_dim()) +
                                              " states and " + std::to_string(d.control_dim()) + " controls, but " +
                                              std::to_string(ns) + " and " + std::to_string(nc) + " are expected");
  }
}

}  // namespace

OcpProblem shuttle_problem(std::shared_ptr<const Dynamics> dyn, bool heating_limit) {
  expect_dims(*dyn, 6, 2);
  const double inf = std::numeric_limits<double>::infinity();
  OcpProblem p;
  p.name = heating_limit ? "shuttle" : "shuttle (no heating limit)";
  p.x_lo = {0.0, -180 * deg, -89 * deg, 1.0, -89 * deg, -180 * deg};
  p.x_hi = {300000.0, 180 * deg, 89 * deg, 40000.0, 89 * deg, 180 * deg};
  p.u_lo = {-90 * deg, -89 * deg};
  p.u_hi = {90 * deg, 1 * deg};
  const std::vector<double> x0 = {260000.0, 0.0, 0.0, 25600.0, -1 * deg, 90 * deg};
  p.x0_lo = p.x0_hi = x0;
  p.xf_lo = {80000.0, -inf, -inf, 2500.0, -5 * deg, -inf};
  p.xf_hi = {80000.0, inf, inf, 2500.0, -5 * deg, inf};
  p.t0 = 0.0;
  p.tf_lo = 1000.0;
  p.tf_hi = 4000.0;
  if (heating_limit) p.path.push_back({output_index(*dyn, "heating_rate"), -inf, 70.0});
  p.mayer = make_mayer([](const auto* xf, auto /*tf*/) { return -xf[2]; });
  p.report = [](const double* xf, double) { return xf[2] / deg; };
  p.report_name = "final latitude [deg]";
  p.state_names = {"h [ft]", "phi [rad]", "theta [rad]", "v [ft/s]", "gamma [rad]", "psi [rad]"};
  p.control_names = {"alpha [rad]", "beta [rad]"};
  const std::vector<double> xg = {80000.0, 75 * deg, 30 * deg, 2500.0, -5 * deg, 0.0};
  p.guess.state = [x0, xg](double s, double* x) {
    for (int k = 0; k < 6; ++k) x[k] = (1.0 - s) * x0[k] + s * xg[k];
  };
  p.guess.control = [](double, double* u) {
    u[0] = 17 * deg;
    u[1] = -60 * deg;
  };
  p.guess.tf = 2000.0;
  p.params = default_parameters(*dyn);
  p.dynamics = std::move(dyn);
  return p;
}

OcpProblem orbit_raising_problem(std::shared_ptr<const Dynamics> dyn) {
  expect_dims(*dyn, 4, 1);
  const double inf = std::numeric_limits<double>::infinity();
  const double mu = default_parameter(*dyn, "mu");
  OcpProblem p;
  p.name = "orbit_raising";
  p.x_lo = {0.5, -10.0, -10.0, -10.0};
  p.x_hi = {10.0, 100.0, 10.0, 10.0};
  p.u_lo = {-std::numbers::pi};
  p.u_hi = {std::numbers::pi};
  p.x0_lo = p.x0_hi = {1.0, 0.0, 0.0, 1.0};
  p.xf_lo = {-inf, -inf, -inf, -inf};
  p.xf_hi = {inf, inf, inf, inf};
  p.t0 = 0.0;
  p.tf_lo = p.tf_hi = 20.0;
  // Eq. 55: minimise -E(tf) = mu / r - (v_r^2 + v_t^2) / 2.
  p.mayer =
      make_mayer([mu](const auto* xf, auto /*tf*/) { return mu / xf[0] - 0.5 * (xf[2] * xf[2] + xf[3] * xf[3]); });
  p.report = [mu](const double* xf, double) { return 0.5 * (xf[2] * xf[2] + xf[3] * xf[3]) - mu / xf[0]; };
  p.report_name = "final specific energy";
  p.state_names = {"r", "theta [rad]", "v_r", "v_t"};
  p.control_names = {"delta [rad]"};
  p.guess.state = [](double s, double* x) {
    x[0] = 1.0;
    x[1] = 20.0 * s;
    x[2] = 0.0;
    x[3] = 1.0;
  };
  p.guess.control = [](double, double* u) { u[0] = 0.0; };
  p.guess.tf = 20.0;
  p.params = default_parameters(*dyn);
  p.dynamics = std::move(dyn);
  return p;
}

OcpProblem make_problem(const Registry& registry, std::string_view name, bool heating_limit) {
  if (name == "shuttle") return shuttle_problem(registry.load_model("shuttle_reentry"), heating_limit);
  if (name == "orbit_raising") return orbit_raising_problem(registry.load_model("orbit_raising"));
  throw Error(ErrorKind::invalid_input,
              "unknown problem '" + std::string(name) + "'; accepted: shuttle, orbit_raising");
}

}  // namespace ocp
SENS_END_NAMESPACE
