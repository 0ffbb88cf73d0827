// sens ocp: the warm start of a solve from a coarser solution (SolveOptions::warm_start): the
// primal point interpolated to the new nodes, and IPOPT's multipliers rebuilt from the continuous
// multiplier densities of the coarse solution (docs/ocp.md, "Warm start").
#include <algorithm>
#include <cstddef>
#include <sens/error.hpp>
#include <sens/ocp/lgr.hpp>
#include <sens/ocp/solver.hpp>
#include <span>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace ocp {
namespace {

// Piecewise-linear interpolation over the ascending points p (constant beyond the ends) of the
// values v[k * stride + c], c = 0..dim-1, at x. Used for the multipliers of inequalities and
// bounds: they are >= 0 and vanish off their active arcs, where a polynomial would ring and change
// sign; a linear interpolant keeps them >= 0.
void linear_at(const std::vector<double>& p, const double* v, int dim, int stride, double x, double* out) {
  const auto m = static_cast<std::ptrdiff_t>(p.size());
  const auto hi = std::upper_bound(p.begin(), p.end(), x) - p.begin();
  if (hi == 0 || hi == m) {
    const std::ptrdiff_t k = hi == 0 ? 0 : m - 1;
    for (int c = 0; c < dim; ++c) out[c] = v[k * stride + c];
    return;
  }
  const std::ptrdiff_t lo = hi - 1;
  const double a = (x - p[lo]) / (p[hi] - p[lo]);
  for (int c = 0; c < dim; ++c) out[c] = (1.0 - a) * v[lo * stride + c] + a * v[hi * stride + c];
}

}  // namespace

std::vector<double> warm_start_point(const Transcription& tr, const OcpSolution& coarse) {
  const int ns = tr.state_dim(), nc = tr.control_dim(), n = tr.nodes();
  if (coarse.state_dim != ns || coarse.control_dim != nc) {
    throw Error(ErrorKind::invalid_input, "warm start from a solution with " + std::to_string(coarse.state_dim) +
                                              " states and " + std::to_string(coarse.control_dim) +
                                              " controls, but the problem has " + std::to_string(ns) + " and " +
                                              std::to_string(nc));
  }
  std::vector<double> z(tr.num_variables(), 0.0);
  std::vector<double> x(ns), u(std::max(nc, 1));
  const double tf = tr.problem().free_final_time() ? coarse.tf : tr.problem().tf_hi;
  for (int i = 0; i <= n; ++i) {
    const double s = 0.5 * (tr.radau().tau[i] + 1.0);
    const double t = coarse.t0 + s * (coarse.tf - coarse.t0);
    coarse.state_at(t, x.data());
    for (int k = 0; k < ns; ++k) z[tr.index_x(i, k)] = x[k];
    if (i > 0) {
      coarse.control_at(t, u.data());
      for (int c = 0; c < nc; ++c) z[tr.index_u(i, c)] = u[c];
    }
  }
  if (tr.index_tf() >= 0) z[tr.index_tf()] = tf;
  return z;
}

// Multipliers. With IPOPT's Lagrangian J + Lambda^T F + nu^T G - z_L^T z + z_U^T z, the
// transcription's sums are quadratures of the continuous Lagrangian's integrals:
//   int lambda^T (x' - f) dt  ~  sum_i w_i k_t lambda_i^T (sum_j D~_ij X_j / k_t - f_i) = sum_i w_i lambda_i^T F_i,
//   int mu^T g dt             ~  sum_i k_t w_i mu_i^T G_i,
// so the NLP multipliers are samples of continuous multipliers times the quadrature weights:
// Lambda_i = -w_i lambda(t_i) (the costate, sign as in OcpSolution), nu_i = k_t w_i mu(t_i), and
// the same for the bound multipliers of the states and controls at the collocation points (a box
// on x(t) or u(t) is a path constraint). Interpolating the raw multipliers would carry the coarse
// weights to the new nodes (at 100 -> 300 nodes a factor ~3 in the interior, ~9 at tf); instead the
// continuous densities are interpolated and multiplied by the new weights: the costate by the
// degree n - 1 Lagrange interpolant on the collocation points (it is smooth, as the controls), the
// path and bound densities piecewise linearly (they are >= 0 and vanish off their arcs). Point
// multipliers are copied: the bounds of X_0 (initial conditions), those of X_n where the final
// box is tighter than the path box (final conditions), and those of tf.
WarmStartIterate warm_start_iterate(const Transcription& tr, const OcpSolution& coarse, bool multipliers) {
  WarmStartIterate it;
  it.z = warm_start_point(tr, coarse);
  const OcpProblem& p = tr.problem();
  const int ns = tr.state_dim(), nc = tr.control_dim(), ng = tr.path_dim(), n = tr.nodes(), nk = coarse.nodes;
  if (!multipliers || !coarse.has_multipliers(ng)) return it;
  const FlippedRadau coarse_lgr = flipped_radau(nk);
  const FlippedRadau& lgr = tr.radau();
  const double kt_coarse = 0.5 * (coarse.tf - coarse.t0);
  const double kt = 0.5 * (tr.final_time(it.z.data()) - p.t0);
  // Coarse collocation points and the densities there (row k - 1 for node k = 1..nk).
  const std::vector<double> pts(coarse.tau.begin() + 1, coarse.tau.end());
  std::vector<double> mu(static_cast<std::size_t>(nk) * std::max(ng, 1), 0.0);
  std::vector<double> xlo(static_cast<std::size_t>(nk) * ns), xhi(xlo.size());
  std::vector<double> ulo(static_cast<std::size_t>(nk) * std::max(nc, 1), 0.0), uhi(ulo.size(), 0.0);
  for (int k = 1; k <= nk; ++k) {
    const double d = 1.0 / (kt_coarse * coarse_lgr.weights[k - 1]);
    for (int g = 0; g < ng; ++g) mu[(k - 1) * ng + g] = d * coarse.path_multipliers[(k - 1) * ng + g];
    for (int s = 0; s < ns; ++s) {
      xlo[(k - 1) * ns + s] = d * coarse.state_bound_lo[k * ns + s];
      xhi[(k - 1) * ns + s] = d * coarse.state_bound_hi[k * ns + s];
    }
    for (int c = 0; c < nc; ++c) {
      ulo[(k - 1) * nc + c] = d * coarse.control_bound_lo[k * nc + c];
      uhi[(k - 1) * nc + c] = d * coarse.control_bound_hi[k * nc + c];
    }
  }
  const BarycentricInterpolant costate_interp(pts);
  const std::span<const double> costates(coarse.costates.data() + ns, static_cast<std::size_t>(nk) * ns);

  it.lambda.assign(tr.num_constraints(), 0.0);
  it.z_lo.assign(tr.num_variables(), 0.0);
  it.z_hi.assign(tr.num_variables(), 0.0);
  std::vector<double> buf(std::max({ns, nc, ng, 1}));
  for (int s = 0; s < ns; ++s) {
    it.z_lo[tr.index_x(0, s)] = coarse.state_bound_lo[s];
    it.z_hi[tr.index_x(0, s)] = coarse.state_bound_hi[s];
  }
  for (int i = 1; i <= n; ++i) {
    const double tau = lgr.tau[i], w = lgr.weights[i - 1];
    costate_interp.evaluate(tau, costates, ns, ns, buf.data());
    for (int s = 0; s < ns; ++s) it.lambda[tr.row_f(i, s)] = -w * buf[s];
    if (ng > 0) {
      linear_at(pts, mu.data(), ng, ng, tau, buf.data());
      for (int g = 0; g < ng; ++g) it.lambda[tr.row_g(i, g)] = kt * w * buf[g];
    }
    linear_at(pts, xlo.data(), ns, ns, tau, buf.data());
    for (int s = 0; s < ns; ++s) it.z_lo[tr.index_x(i, s)] = kt * w * buf[s];
    linear_at(pts, xhi.data(), ns, ns, tau, buf.data());
    for (int s = 0; s < ns; ++s) it.z_hi[tr.index_x(i, s)] = kt * w * buf[s];
    if (nc > 0) {
      linear_at(pts, ulo.data(), nc, nc, tau, buf.data());
      for (int c = 0; c < nc; ++c) it.z_lo[tr.index_u(i, c)] = kt * w * buf[c];
      linear_at(pts, uhi.data(), nc, nc, tau, buf.data());
      for (int c = 0; c < nc; ++c) it.z_hi[tr.index_u(i, c)] = kt * w * buf[c];
    }
  }
  for (int s = 0; s < ns; ++s) {  // final conditions: point multipliers
    if (p.xf_lo[s] > p.x_lo[s]) it.z_lo[tr.index_x(n, s)] = coarse.state_bound_lo[nk * ns + s];
    if (p.xf_hi[s] < p.x_hi[s]) it.z_hi[tr.index_x(n, s)] = coarse.state_bound_hi[nk * ns + s];
  }
  if (tr.index_tf() >= 0) {
    it.z_lo[tr.index_tf()] = coarse.tf_bound_lo;
    it.z_hi[tr.index_tf()] = coarse.tf_bound_hi;
  }
  return it;
}

}  // namespace ocp
SENS_END_NAMESPACE
