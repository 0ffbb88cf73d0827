#include <algorithm>
#include <cmath>
#include <sens/error.hpp>
#include <sens/ocp/solution.hpp>

SENS_BEGIN_NAMESPACE
namespace ocp {

void OcpSolution::build_interpolants() {
  const auto n = static_cast<std::size_t>(nodes);
  if (tau.size() != n + 1 || states.size() != (n + 1) * state_dim || controls.size() != (n + 1) * control_dim) {
    throw Error(ErrorKind::invalid_input, "solution of '" + problem + "': node data of inconsistent sizes (" +
                                              std::to_string(tau.size()) + " times for " + std::to_string(nodes) +
                                              " nodes)");
  }
  m_state_interp = BarycentricInterpolant(tau);
  m_control_interp = BarycentricInterpolant(std::vector<double>(tau.begin() + 1, tau.end()));
  m_control_nodes.assign(controls.begin() + control_dim, controls.end());
}

bool OcpSolution::has_multipliers(int path_dim) const {
  const auto n = static_cast<std::size_t>(nodes);
  const auto xs = (n + 1) * static_cast<std::size_t>(state_dim);
  const auto us = (n + 1) * static_cast<std::size_t>(control_dim);
  return nodes > 0 && costates.size() == xs && path_multipliers.size() == n * static_cast<std::size_t>(path_dim) &&
         state_bound_lo.size() == xs && state_bound_hi.size() == xs && control_bound_lo.size() == us &&
         control_bound_hi.size() == us;
}

void OcpSolution::state_at(double time, double* x) const {
  m_state_interp.evaluate(tau_of(time), states, state_dim, state_dim, x);
}

void OcpSolution::control_at(double time, double* u) const {
  if (control_dim == 0) return;
  m_control_interp.evaluate(tau_of(time), m_control_nodes, control_dim, control_dim, u);
}

Discrepancy discrepancy(const OcpProblem& problem, const OcpSolution& sol, double tol) {
  const Dynamics& dynamics = *problem.dynamics;
  const std::vector<double> params = problem.params.empty() ? default_parameters(dynamics) : problem.params;
  const int ns = sol.state_dim, nc = sol.control_dim, n = sol.nodes;
  Discrepancy out;
  out.mean.assign(ns, 0.0);
  out.max.assign(ns, 0.0);
  out.propagated.assign(static_cast<std::size_t>(n + 1) * ns, 0.0);
  std::vector<double> x(sol.states.begin(), sol.states.begin() + ns), u(std::max(nc, 1));
  std::copy(x.begin(), x.end(), out.propagated.begin());
  auto f = [&](double t, const double* xs, double* dxdt) {
    sol.control_at(t, u.data());
    dynamics.rhs(t, xs, u.data(), params.data(), dxdt);
  };
  IntegratorOptions opt;
  opt.rtol = tol;
  opt.atol = tol;
  IntegratorWorkspace<double> ws(ns);
  for (int i = 1; i <= n; ++i) {
    const IntegrationStats st = integrate_adaptive(f, ns, ns, sol.t[i - 1], sol.t[i], x.data(), opt, ws);
    if (st.status != IntegrationStatus::success) {
      out.ok = false;
      out.message = "the propagation stopped at t = " + std::to_string(st.t_end);
      for (int k = i; k <= n; ++k)
        for (int s = 0; s < ns; ++s) out.propagated[k * ns + s] = std::nan("");
      break;
    }
    std::copy(x.begin(), x.end(), out.propagated.begin() + static_cast<std::ptrdiff_t>(i) * ns);
  }
  for (int i = 0; i <= n; ++i)
    for (int s = 0; s < ns; ++s) {
      const double e = std::fabs(out.propagated[i * ns + s] - sol.states[i * ns + s]);
      out.mean[s] += e / (n + 1);
      out.max[s] = std::isnan(e) || std::isnan(out.max[s]) ? std::nan("") : std::max(out.max[s], e);
    }
  return out;
}

}  // namespace ocp
SENS_END_NAMESPACE
