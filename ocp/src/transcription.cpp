// sens ocp: the flipped Radau transcription's NLP functions (ocp/transcription.hpp): the
// constraints, their Jacobian by the chosen pointwise scheme and the exact hyper-dual Hessian of
// the Lagrangian, with their sparsity. One subject (the NLP of Eq. 11-15, 33-43 of the dual-number
// paper, D'Onofrio, Sagliano and Arslantas) kept in one file although it is over 450 lines.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sens/diff/pointwise.hpp>
#include <sens/diff/stencils.hpp>
#include <sens/error.hpp>
#include <sens/ocp/transcription.hpp>
#include <string>

SENS_BEGIN_NAMESPACE
namespace ocp {

namespace {

constexpr int max_outputs = 32;

bool finite(double v) { return std::isfinite(v); }

}  // namespace

JacobianScheme parse_jacobian_scheme(std::string_view s) {
  if (s == "dual") return JacobianScheme::dual;
  if (s == "cd3") return JacobianScheme::cd3;
  if (s == "cd5") return JacobianScheme::cd5;
  if (s == "cd7") return JacobianScheme::cd7;
  if (s == "complex-step") return JacobianScheme::complex_step;
  throw Error(ErrorKind::invalid_input,
              "unknown Jacobian scheme '" + std::string(s) + "'; accepted: dual, cd3, cd5, cd7, complex-step");
}

const char* to_string(JacobianScheme s) noexcept {
  switch (s) {
    case JacobianScheme::dual:
      return "dual";
    case JacobianScheme::cd3:
      return "cd3";
    case JacobianScheme::cd5:
      return "cd5";
    case JacobianScheme::cd7:
      return "cd7";
    case JacobianScheme::complex_step:
      return "complex-step";
  }
  return "?";
}

void validate(const OcpProblem& p) {
  auto fail = [&](const std::string& what) {
    throw Error(ErrorKind::invalid_input, "optimal control problem '" + p.name + "': " + what);
  };
  if (!p.dynamics) fail("no dynamics");
  const auto ns = static_cast<std::size_t>(p.dynamics->state_dim());
  const auto nc = static_cast<std::size_t>(p.dynamics->control_dim());
  auto size_is = [&](const std::vector<double>& v, std::size_t n, const char* what) {
    if (v.size() != n)
      fail(std::string(what) + " has " + std::to_string(v.size()) + " values, but " + std::to_string(n) +
           " are expected");
  };
  size_is(p.x_lo, ns, "x_lo");
  size_is(p.x_hi, ns, "x_hi");
  size_is(p.x0_lo, ns, "x0_lo");
  size_is(p.x0_hi, ns, "x0_hi");
  size_is(p.xf_lo, ns, "xf_lo");
  size_is(p.xf_hi, ns, "xf_hi");
  size_is(p.u_lo, nc, "u_lo");
  size_is(p.u_hi, nc, "u_hi");
  if (static_cast<int>(ns + nc) > SENS_MAX_WIDTH)
    fail("state plus control dimension " + std::to_string(ns + nc) + " exceeds the dual-number width " +
         std::to_string(SENS_MAX_WIDTH));
  if (p.free_final_time() && static_cast<int>(ns) + 1 > SENS_MAX_WIDTH)
    fail("the Mayer term needs state dimension + 1 <= " + std::to_string(SENS_MAX_WIDTH));
  if (!(p.tf_lo <= p.tf_hi) || !(p.tf_lo > p.t0)) fail("need t0 < tf_lo <= tf_hi");
  const int no = p.dynamics->output_dim();
  if (no > max_outputs) fail("more than " + std::to_string(max_outputs) + " model outputs");
  for (const auto& c : p.path)
    if (c.output < 0 || c.output >= no)
      fail("path constraint on output " + std::to_string(c.output) + ", but the model has " + std::to_string(no) +
           " outputs");
  if (p.lagrange_output >= no) fail("running cost on output " + std::to_string(p.lagrange_output) + " out of range");
  if (!p.mayer && p.lagrange_output < 0) fail("no cost: give a Mayer term or a running-cost output");
  if (!p.guess.state || !p.guess.control) fail("no initial guess");
  if (!p.params.empty()) {
    if (p.params.size() != p.dynamics->parameter_specs().size())
      fail("params has " + std::to_string(p.params.size()) + " values, but the model has " +
           std::to_string(p.dynamics->parameter_specs().size()) + " parameters");
    for (std::size_t k = 0; k < p.params.size(); ++k) check_parameter(*p.dynamics, static_cast<int>(k), p.params[k]);
  }
}

Transcription::Transcription(OcpProblem problem, int nodes, JacobianScheme scheme)
    : m_p(std::move(problem)), m_scheme(scheme) {
  if (nodes < 3) {
    throw Error(ErrorKind::invalid_input,
                "the number of nodes must be >= 3, but a value of " + std::to_string(nodes) + " was given");
  }
  validate(m_p);
  if (m_p.params.empty()) m_p.params = default_parameters(*m_p.dynamics);
  m_n = nodes;
  m_ns = m_p.dynamics->state_dim();
  m_nc = m_p.dynamics->control_dim();
  m_w = m_ns + m_nc;
  m_ng = static_cast<int>(m_p.path.size());
  m_nl = m_p.lagrange_output >= 0 ? 1 : 0;
  m_nq = m_ns + m_ng + m_nl;
  m_no = m_p.dynamics->output_dim();
  m_free_tf = m_p.free_final_time();
  m_nv = m_ns + m_n * m_w + (m_free_tf ? 1 : 0);
  m_nm = m_n * (m_ns + m_ng);
  m_lgr = flipped_radau(m_n);
  m_q.assign(m_nq, 0.0);
  m_dq.assign(static_cast<std::size_t>(m_nq) * m_w, 0.0);
  m_d2q.assign(static_cast<std::size_t>(m_nq) * m_w * m_w, 0.0);

  // ---- Jacobian pattern (built once) ----
  auto add = [&](int r, int c) {
    m_jrow.push_back(r);
    m_jcol.push_back(c);
    return static_cast<int>(m_jrow.size()) - 1;
  };
  m_jd_pos.assign(static_cast<std::size_t>(m_n) * m_ns * (m_n + 1), -1);
  m_jnode_pos.assign(static_cast<std::size_t>(m_n) * (m_ns + m_ng) * m_w, -1);
  m_jtf_pos.assign(static_cast<std::size_t>(m_n) * m_ns, -1);
  for (int i = 1; i <= m_n; ++i) {
    for (int s = 0; s < m_ns; ++s) {
      const int r = row_f(i, s);
      int* node = &m_jnode_pos[(static_cast<std::size_t>(i - 1) * (m_ns + m_ng) + s) * m_w];
      int* dpos = &m_jd_pos[(static_cast<std::size_t>(i - 1) * m_ns + s) * (m_n + 1)];
      for (int j = 0; j <= m_n; ++j) {
        if (j == i) {
          for (int k = 0; k < m_w; ++k) node[k] = add(r, k < m_ns ? index_x(i, k) : index_u(i, k - m_ns));
          dpos[j] = node[s];
        } else {
          dpos[j] = add(r, index_x(j, s));
        }
      }
      if (m_free_tf) m_jtf_pos[static_cast<std::size_t>(i - 1) * m_ns + s] = add(r, index_tf());
    }
  }
  for (int i = 1; i <= m_n; ++i) {
    for (int k = 0; k < m_ng; ++k) {
      int* node = &m_jnode_pos[(static_cast<std::size_t>(i - 1) * (m_ns + m_ng) + m_ns + k) * m_w];
      for (int c = 0; c < m_w; ++c) node[c] = add(row_g(i, k), c < m_ns ? index_x(i, c) : index_u(i, c - m_ns));
    }
  }

  // ---- Hessian pattern (lower triangle) ----
  auto hadd = [&](int r, int c) {
    m_hrow.push_back(std::max(r, c));
    m_hcol.push_back(std::min(r, c));
  };
  m_hnode_start.assign(m_n, 0);
  m_htf_start.assign(m_n, -1);
  for (int i = 1; i <= m_n; ++i) {
    m_hnode_start[i - 1] = static_cast<int>(m_hrow.size());
    const int base = index_x(i, 0);  // X_i U_i are contiguous
    for (int r = 0; r < m_w; ++r)
      for (int c = 0; c <= r; ++c) hadd(base + r, base + c);
    if (m_free_tf) {
      m_htf_start[i - 1] = static_cast<int>(m_hrow.size());
      for (int c = 0; c < m_w; ++c) hadd(index_tf(), base + c);
    }
  }
  if (m_free_tf) {
    m_htftf = static_cast<int>(m_hrow.size());
    hadd(index_tf(), index_tf());
  }
}

double Transcription::node_time(int i, double tf) const { return m_p.t0 + 0.5 * (tf - m_p.t0) * (m_lgr.tau[i] + 1.0); }

void Transcription::bounds(double* z_lo, double* z_hi, double* g_lo, double* g_hi) const {
  for (int s = 0; s < m_ns; ++s) {
    z_lo[index_x(0, s)] = std::max(m_p.x_lo[s], m_p.x0_lo[s]);
    z_hi[index_x(0, s)] = std::min(m_p.x_hi[s], m_p.x0_hi[s]);
  }
  for (int i = 1; i <= m_n; ++i) {
    for (int s = 0; s < m_ns; ++s) {
      double lo = m_p.x_lo[s], hi = m_p.x_hi[s];
      if (i == m_n) {
        lo = std::max(lo, m_p.xf_lo[s]);
        hi = std::min(hi, m_p.xf_hi[s]);
      }
      z_lo[index_x(i, s)] = lo;
      z_hi[index_x(i, s)] = hi;
    }
    for (int c = 0; c < m_nc; ++c) {
      z_lo[index_u(i, c)] = m_p.u_lo[c];
      z_hi[index_u(i, c)] = m_p.u_hi[c];
    }
  }
  if (m_free_tf) {
    z_lo[index_tf()] = m_p.tf_lo;
    z_hi[index_tf()] = m_p.tf_hi;
  }
  for (int r = 0; r < m_n * m_ns; ++r) g_lo[r] = g_hi[r] = 0.0;
  for (int i = 1; i <= m_n; ++i)
    for (int k = 0; k < m_ng; ++k) {
      g_lo[row_g(i, k)] = m_p.path[k].lo;
      g_hi[row_g(i, k)] = m_p.path[k].hi;
    }
}

// q = ( f (ns) | selected path outputs (ng) | running-cost output (nl) ) at one node.
template <class S>
void Transcription::node_eval(double t, const S* zi, S* q) const {
  m_p.dynamics->rhs(t, zi, zi + m_ns, m_p.params.data(), q);
  if (m_ng + m_nl == 0) return;
  std::array<S, max_outputs> y{};
  m_p.dynamics->outputs(t, zi, zi + m_ns, m_p.params.data(), y.data());
  for (int k = 0; k < m_ng; ++k) q[m_ns + k] = y[m_p.path[k].output];
  if (m_nl) q[m_ns + m_ng] = y[m_p.lagrange_output];
}

template <class S>
void Transcription::constraint_vector_impl(const S* z, S* c) const {
  const S tf = m_free_tf ? z[m_nv - 1] : S(m_p.tf_hi);
  const S kt = 0.5 * (tf - m_p.t0);
  const double tf_v = m_free_tf ? std::real(std::complex<double>(z[m_nv - 1])) : m_p.tf_hi;
  S J = m_p.mayer ? m_p.mayer->eval(z + index_x(m_n, 0), tf) : S(0.0);
  std::vector<S> q(m_nq);
  for (int i = 1; i <= m_n; ++i) {
    node_eval(node_time(i, tf_v), z + index_x(i, 0), q.data());
    for (int s = 0; s < m_ns; ++s) {
      S sum(0.0);
      for (int j = 0; j <= m_n; ++j) sum += m_lgr.D(i, j) * z[index_x(j, s)];
      c[1 + row_f(i, s)] = sum - kt * q[s];
    }
    for (int k = 0; k < m_ng; ++k) c[1 + row_g(i, k)] = q[m_ns + k];
    if (m_nl) J += kt * m_lgr.weights[i - 1] * q[m_ns + m_ng];
  }
  c[0] = J;
}

void Transcription::constraint_vector(const double* z, double* c) const { constraint_vector_impl(z, c); }
void Transcription::constraint_vector(const std::complex<double>* z, std::complex<double>* c) const {
  constraint_vector_impl(z, c);
}

double Transcription::objective(const double* z) const {
  const double tf = final_time(z);
  double J = m_p.mayer ? m_p.mayer->eval(z + index_x(m_n, 0), tf) : 0.0;
  if (m_nl) {
    const double kt = 0.5 * (tf - m_p.t0);
    for (int i = 1; i <= m_n; ++i) {
      node_eval(node_time(i, tf), z + index_x(i, 0), m_q.data());
      J += kt * m_lgr.weights[i - 1] * m_q[m_ns + m_ng];
    }
  }
  return J;
}

void Transcription::mayer_derivatives(const double* xf, double tf, double* grad, double* hess) const {
  // grad: ns + 1 (xf, tf); hess: (ns + 1)^2 dense.
  const int m = m_ns + 1;
  std::fill(grad, grad + m, 0.0);
  std::fill(hess, hess + m * m, 0.0);
  if (!m_p.mayer) return;
  if (m > SENS_MAX_WIDTH) {
    throw Error(ErrorKind::unsupported,
                "the Mayer term needs state dimension + 1 <= " + std::to_string(SENS_MAX_WIDTH));
  }
  std::array<MayerHyperDual, SENS_MAX_WIDTH> x{};
  for (int s = 0; s < m_ns; ++s) x[s] = MayerHyperDual::variable(xf[s], s);
  const MayerHyperDual t = MayerHyperDual::variable(tf, m_ns);
  const MayerHyperDual J = m_p.mayer->eval(x.data(), t);
  for (int a = 0; a < m; ++a) {
    grad[a] = J.g[a];
    for (int b = 0; b < m; ++b) hess[a * m + b] = J.hess(a, b);
  }
}

void Transcription::objective_gradient(const double* z, double* grad) const {
  std::fill(grad, grad + m_nv, 0.0);
  const double tf = final_time(z);
  if (m_p.mayer) {
    std::array<double, SENS_MAX_WIDTH + 1> g{};
    std::array<double, (SENS_MAX_WIDTH + 1) * (SENS_MAX_WIDTH + 1)> h{};
    mayer_derivatives(z + index_x(m_n, 0), tf, g.data(), h.data());
    for (int s = 0; s < m_ns; ++s) grad[index_x(m_n, s)] += g[s];
    if (m_free_tf) grad[index_tf()] += g[m_ns];
  }
  if (m_nl) {
    const double kt = 0.5 * (tf - m_p.t0);
    const int l = m_ns + m_ng;
    for (int i = 1; i <= m_n; ++i) {
      node_jacobian(node_time(i, tf), z + index_x(i, 0), m_q.data(), m_dq.data());
      const double w = m_lgr.weights[i - 1];
      for (int k = 0; k < m_w; ++k) grad[index_x(i, 0) + k] += kt * w * m_dq[l * m_w + k];
      if (m_free_tf) grad[index_tf()] += 0.5 * w * m_q[l];
    }
  }
}

void Transcription::constraints(const double* z, double* g) const {
  const double tf = final_time(z);
  const double kt = 0.5 * (tf - m_p.t0);
  for (int i = 1; i <= m_n; ++i) {
    node_eval(node_time(i, tf), z + index_x(i, 0), m_q.data());
    for (int s = 0; s < m_ns; ++s) {
      double sum = 0.0;
      const double* drow = &m_lgr.d[static_cast<std::size_t>(i - 1) * (m_n + 1)];
      for (int j = 0; j <= m_n; ++j) sum += drow[j] * z[index_x(j, s)];
      g[row_f(i, s)] = sum - kt * m_q[s];
    }
    for (int k = 0; k < m_ng; ++k) g[row_g(i, k)] = m_q[m_ns + k];
  }
}

double Transcription::typical(int var) const {
  // var < ns: a state component, else a control component.
  const bool is_state = var < m_ns;
  const int k = is_state ? var : var - m_ns;
  const std::vector<double>& ty = is_state ? m_p.x_typical : m_p.u_typical;
  if (static_cast<int>(ty.size()) > k && ty[k] > 0.0) return ty[k];
  const double lo = is_state ? m_p.x_lo[k] : m_p.u_lo[k];
  const double hi = is_state ? m_p.x_hi[k] : m_p.u_hi[k];
  if (finite(lo) && finite(hi) && hi > lo) return hi - lo;
  return 1.0;
}

void Transcription::node_jacobian(double t, const double* zi, double* q, double* dq) const {
  const int w = m_w, nq = m_nq;
  auto f = [&](const auto* z, auto* out) { node_eval(t, z, out); };
  switch (m_scheme) {
    case JacobianScheme::dual:  // Eq. 42: one evaluation in Dual<w>, seeded with the identity on (X_i, U_i)
      diff::dual_jacobian(f, w, nq, zi, q, dq);
      return;
    case JacobianScheme::complex_step: {
      // f(z + i h e_k) = f(z) + i h f'(z) e_k + O(h^2): Im / h is f' without cancellation.
      std::array<double, SENS_MAX_WIDTH> h{};
      for (int k = 0; k < w; ++k) h[k] = 1e-30 * std::max(std::fabs(zi[k]), typical(k));
      diff::complex_step_jacobian(f, w, nq, zi, h.data(), q, dq);
      return;
    }
    case JacobianScheme::cd3:
    case JacobianScheme::cd5:
    case JacobianScheme::cd7: {
      // The step balances truncation (h^p) and rounding (eps / h): h = eps^(1/(p+1)) * max(|z_k|, 1),
      // p = 2, 4, 6 (diff::default_relative_step). A box-range scale would make the steps of loosely
      // bounded variables far too large.
      const diff::CentralStencil& st = diff::central_stencil(m_scheme == JacobianScheme::cd3   ? 3
                                                             : m_scheme == JacobianScheme::cd5 ? 5
                                                                                               : 7);
      const double rel = diff::default_relative_step(st, 1);
      std::array<double, SENS_MAX_WIDTH> h{};
      for (int k = 0; k < w; ++k) h[k] = diff::representable_step(zi[k], rel * std::max(std::fabs(zi[k]), 1.0));
      node_eval(t, zi, q);
      diff::central_jacobian(f, st, w, nq, zi, h.data(), dq);
      return;
    }
  }
}

void Transcription::node_hessian(double t, const double* zi, double* q, double* dq, double* d2q) const {
  auto f = [&](const auto* z, auto* out) { node_eval(t, z, out); };
  diff::hyperdual_hessian(f, m_w, m_nq, zi, q, dq, d2q);
}

void Transcription::jacobian_values(const double* z, double* values) const {
  const double tf = final_time(z);
  const double kt = 0.5 * (tf - m_p.t0);
  const int w = m_w;
  for (int i = 1; i <= m_n; ++i) {
    node_jacobian(node_time(i, tf), z + index_x(i, 0), m_q.data(), m_dq.data());
    const int* node = &m_jnode_pos[static_cast<std::size_t>(i - 1) * (m_ns + m_ng) * w];
    // Jac_Du (Eq. 41): -k_t df/dz_i on the F rows, dy/dz_i on the G rows.
    for (int s = 0; s < m_ns; ++s)
      for (int k = 0; k < w; ++k) values[node[s * w + k]] = -kt * m_dq[s * w + k];
    for (int g = 0; g < m_ng; ++g)
      for (int k = 0; k < w; ++k) values[node[(m_ns + g) * w + k]] = m_dq[(m_ns + g) * w + k];
    // Jac_Ps (Eq. 39-40): the constant D~ entries; the diagonal one adds to the Jac_Du entry.
    const double* drow = &m_lgr.d[static_cast<std::size_t>(i - 1) * (m_n + 1)];
    for (int s = 0; s < m_ns; ++s) {
      const int* dpos = &m_jd_pos[(static_cast<std::size_t>(i - 1) * m_ns + s) * (m_n + 1)];
      for (int j = 0; j <= m_n; ++j) {
        if (j == i)
          values[dpos[j]] += drow[j];
        else
          values[dpos[j]] = drow[j];
      }
    }
    // Jac_Th (Eq. 43): dF_i/dtf = -f_i / 2.
    if (m_free_tf)
      for (int s = 0; s < m_ns; ++s) values[m_jtf_pos[static_cast<std::size_t>(i - 1) * m_ns + s]] = -0.5 * m_q[s];
  }
}

void Transcription::hessian_values(const double* z, double sigma, const double* lambda, double* values) const {
  const double tf = final_time(z);
  const double kt = 0.5 * (tf - m_p.t0);
  const int w = m_w;
  const int l = m_ns + m_ng;
  std::vector<double> coef(m_nq), coef_tf(m_nq);
  for (int i = 1; i <= m_n; ++i) {
    node_hessian(node_time(i, tf), z + index_x(i, 0), m_q.data(), m_dq.data(), m_d2q.data());
    const double wi = m_lgr.weights[i - 1];
    for (int s = 0; s < m_ns; ++s) {
      coef[s] = -kt * lambda[row_f(i, s)];
      coef_tf[s] = -0.5 * lambda[row_f(i, s)];
    }
    for (int g = 0; g < m_ng; ++g) {
      coef[m_ns + g] = lambda[row_g(i, g)];
      coef_tf[m_ns + g] = 0.0;
    }
    if (m_nl) {
      coef[l] = sigma * kt * wi;
      coef_tf[l] = sigma * 0.5 * wi;
    }
    double* hv = values + m_hnode_start[i - 1];
    int e = 0;
    for (int r = 0; r < w; ++r)
      for (int c = 0; c <= r; ++c, ++e) {
        double sum = 0.0;
        for (int k = 0; k < m_nq; ++k) sum += coef[k] * m_d2q[(static_cast<std::size_t>(k) * w + c) * w + r];
        hv[e] = sum;
      }
    if (m_free_tf) {
      double* tv = values + m_htf_start[i - 1];
      for (int c = 0; c < w; ++c) {
        double sum = 0.0;
        for (int k = 0; k < m_nq; ++k) sum += coef_tf[k] * m_dq[k * w + c];
        tv[c] = sum;
      }
    }
  }
  if (m_free_tf) values[m_htftf] = 0.0;
  if (m_p.mayer && sigma != 0.0) {
    const int m = m_ns + 1;
    std::array<double, SENS_MAX_WIDTH + 1> g{};
    std::array<double, (SENS_MAX_WIDTH + 1) * (SENS_MAX_WIDTH + 1)> h{};
    mayer_derivatives(z + index_x(m_n, 0), tf, g.data(), h.data());
    double* hv = values + m_hnode_start[m_n - 1];
    int e = 0;
    for (int r = 0; r < w; ++r)
      for (int c = 0; c <= r; ++c, ++e)
        if (r < m_ns) hv[e] += sigma * h[r * m + c];
    if (m_free_tf) {
      double* tv = values + m_htf_start[m_n - 1];
      for (int c = 0; c < m_ns; ++c) tv[c] += sigma * h[m_ns * m + c];
      values[m_htftf] += sigma * h[m_ns * m + m_ns];
    }
  }
}

NlpScaling Transcription::automatic_scaling(const double* z) const {
  NlpScaling sc;
  sc.variables.assign(m_nv, 1.0);
  sc.constraints.assign(m_nm, 1.0);
  for (int i = 0; i <= m_n; ++i) {
    for (int s = 0; s < m_ns; ++s) sc.variables[index_x(i, s)] = 1.0 / typical(s);
    if (i > 0)
      for (int c = 0; c < m_nc; ++c) sc.variables[index_u(i, c)] = 1.0 / typical(m_ns + c);
  }
  if (m_free_tf) sc.variables[index_tf()] = 1.0 / std::max(std::fabs(z[index_tf()]), 1e-300);
  for (int i = 1; i <= m_n; ++i) {
    for (int s = 0; s < m_ns; ++s) sc.constraints[row_f(i, s)] = 1.0 / typical(s);
    for (int g = 0; g < m_ng; ++g) {
      const double lo = m_p.path[g].lo, hi = m_p.path[g].hi;
      double mag = 0.0;
      if (finite(lo)) mag = std::max(mag, std::fabs(lo));
      if (finite(hi)) mag = std::max(mag, std::fabs(hi));
      sc.constraints[row_g(i, g)] = mag > 0.0 ? 1.0 / mag : 1.0;
    }
  }
  std::vector<double> grad(m_nv);
  objective_gradient(z, grad.data());
  double gmax = 0.0;
  for (int k = 0; k < m_nv; ++k) gmax = std::max(gmax, std::fabs(grad[k]) / sc.variables[k]);
  sc.objective = gmax > 0.0 ? std::clamp(1.0 / gmax, 1e-8, 1e8) : 1.0;
  return sc;
}

std::vector<double> Transcription::cold_start() const {
  std::vector<double> z(m_nv, 0.0);
  const double tf = m_p.guess.tf;
  std::vector<double> x(m_ns), u(m_nc);
  for (int i = 0; i <= m_n; ++i) {
    const double s = 0.5 * (m_lgr.tau[i] + 1.0);
    m_p.guess.state(s, x.data());
    for (int k = 0; k < m_ns; ++k) z[index_x(i, k)] = x[k];
    if (i > 0) {
      m_p.guess.control(s, u.data());
      for (int c = 0; c < m_nc; ++c) z[index_u(i, c)] = u[c];
    }
  }
  if (m_free_tf) z[index_tf()] = tf;
  return z;
}

}  // namespace ocp
SENS_END_NAMESPACE
