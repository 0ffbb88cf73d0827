#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <sens/backend_support.hpp>
#include <sens/backends/finite_difference.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends {

namespace {

// Central-difference weights c_s for offsets s = -r..r (index s + r), and the divisor.
struct Stencil {
  int r;
  double first[7];
  double first_div;
  double second[7];
  double second_div;
};

Stencil stencil_of(int points) {
  switch (points) {
    case 3:
      return {1, {-1, 0, 1}, 2, {1, -2, 1}, 1};
    case 5:
      return {2, {1, -8, 0, 8, -1}, 12, {-1, 16, -30, 16, -1}, 12};
    default:
      return {3, {-1, 9, -45, 0, 45, -9, 1}, 60, {2, -27, 270, -490, 270, -27, 2}, 180};
  }
}

// Propagates the state from z = (x0, u) with plain doubles, on the frozen mesh or adaptively.
class Propagator {
 public:
  Propagator(const Dynamics& d, const Problem& p, bool frozen, Result& r) : m_d(d), m_p(p), m_frozen(frozen), m_r(r) {
    m_ws.resize(d.state_dim());
  }

  // Nominal run; records the mesh the frozen runs replay.
  std::vector<double> nominal() {
    const int n = m_d.state_dim();
    std::vector<double> x(m_p.x0);
    const double* u = m_p.u.data();
    auto f = [this, u](double t, const double* xs, double* dx) { m_d.rhs(t, xs, u, dx); };
    const auto stats =
        rk87_integrate(f, n, n, m_p.t0, m_p.tf, x.data(), m_p.integrator, m_ws, MeshRecorder{&m_t, &m_h});
    require_success("finite-difference", stats, m_p);
    add_stats(m_r, stats);
    if (m_p.record_mesh) {
      m_r.mesh_t = m_t;
      m_r.mesh_h = m_h;
    }
    return x;
  }

  std::vector<double> run(const std::vector<double>& z) {
    const int n = m_d.state_dim();
    std::vector<double> x(z.begin(), z.begin() + n);
    const double* u = z.data() + n;
    auto f = [this, u](double t, const double* xs, double* dx) { m_d.rhs(t, xs, u, dx); };
    IntegrationStats stats;
    if (m_frozen) {
      stats = rk87_integrate_on_mesh(f, n, m_t.data(), m_h.data(), static_cast<long>(m_t.size()), x.data(), m_ws);
    } else {
      stats = rk87_integrate(f, n, n, m_p.t0, m_p.tf, x.data(), m_p.integrator, m_ws);
    }
    require_success("finite-difference (perturbed run)", stats, m_p);
    m_r.rhs_evaluations += stats.rhs_evaluations;
    return x;
  }

 private:
  const Dynamics& m_d;
  const Problem& m_p;
  bool m_frozen;
  Result& m_r;
  Rk87Workspace<double> m_ws;
  std::vector<double> m_t, m_h;
};

}  // namespace

double default_fd_step(int stencil, int derivative_order) {
  const double eps = std::numeric_limits<double>::epsilon();
  return std::pow(eps, 1.0 / (stencil + (derivative_order == 2 ? 1 : 0)));
}

std::string_view FiniteDifferenceBackend::description() const {
  return "central differences (CD3/CD5/CD7) of the whole propagation, on the nominal mesh by default";
}

std::vector<OptionSpec> FiniteDifferenceBackend::options() const {
  return {{"stencil", "5", "3, 5 or 7 points (the paper's CD3, CD5, CD7)"},
          {"step", "auto",
           "relative step h_j = step * max(|z_j|, 1); auto: eps^(1/p) (first) and eps^(1/(p+1)) (second derivatives)"},
          {"mesh", "frozen", "frozen: perturbed runs replay the nominal mesh; adaptive: they re-run the step control"}};
}

Result FiniteDifferenceBackend::propagate(const Dynamics& d, const Problem& p) const {
  const OptionValues opts(name(), options(), p.options);
  const int points = static_cast<int>(opts.integer("stencil", 3, 7));
  if (points != 3 && points != 5 && points != 7) {
    throw Error(
        ErrorKind::invalid_input,
        fmt::format("backend 'finite-difference': option stencil must be 3, 5 or 7, but '{}' was given", points));
  }
  const bool frozen = opts.choice("mesh", {"frozen", "adaptive"}) == "frozen";
  const bool auto_step = opts.str("step") == "auto";
  const double step1 = auto_step ? default_fd_step(points, 1) : opts.real("step", 1e-300, 1.0);
  const double step2 = auto_step ? default_fd_step(points, 2) : step1;

  Result r = make_result(d, p);
  const int n = r.n, m = r.m, w = n + m;
  const Stencil st = stencil_of(points);
  Propagator prop(d, p, frozen, r);
  r.xf = prop.nominal();

  std::vector<double> z0(p.x0);
  z0.insert(z0.end(), p.u.begin(), p.u.end());
  auto h_of = [&](int j, double step) { return step * std::max(std::abs(z0[j]), 1.0); };

  // First derivatives, column by column: J[:, j] = sum_s c_s f(z + s h e_j) / (div h).
  std::vector<double> jac(static_cast<std::size_t>(n) * w, 0.0);
  for (int j = 0; j < w; ++j) {
    const double h = h_of(j, step1);
    for (int s = -st.r; s <= st.r; ++s) {
      const double c = st.first[s + st.r];
      if (c == 0.0) continue;
      std::vector<double> z(z0);
      z[j] += s * h;
      const auto x = prop.run(z);
      for (int i = 0; i < n; ++i) jac[i * w + j] += c * x[i];
    }
    for (int i = 0; i < n; ++i) jac[i * w + j] /= st.first_div * h;
  }
  r.stm.resize(static_cast<std::size_t>(n) * n);
  r.dxf_du.resize(static_cast<std::size_t>(n) * m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) r.stm[i * n + j] = jac[i * w + j];
    for (int j = 0; j < m; ++j) r.dxf_du[i * m + j] = jac[i * w + n + j];
  }
  if (p.order < 2) return r;

  // Second derivatives with respect to the state.
  r.stt.assign(static_cast<std::size_t>(n) * n * n, 0.0);
  const std::vector<double> x0f = frozen ? prop.run(z0) : r.xf;  // f(z0) on the same map
  for (int j = 0; j < n; ++j) {
    const double hj = h_of(j, step2);
    // Pure: sum_s c2_s f(z + s h e_j) / (div2 h^2).
    std::vector<double> acc(n, 0.0);
    for (int s = -st.r; s <= st.r; ++s) {
      const double c = st.second[s + st.r];
      std::vector<double> z(z0);
      z[j] += s * hj;
      const auto x = s == 0 ? x0f : prop.run(z);
      for (int i = 0; i < n; ++i) acc[i] += c * x[i];
    }
    for (int i = 0; i < n; ++i) r.stt[(i * n + j) * n + j] = acc[i] / (st.second_div * hj * hj);
    // Mixed: the first-derivative stencil in j and in k.
    for (int k = j + 1; k < n; ++k) {
      const double hk = h_of(k, step2);
      std::fill(acc.begin(), acc.end(), 0.0);
      for (int a = -st.r; a <= st.r; ++a) {
        const double ca = st.first[a + st.r];
        if (ca == 0.0) continue;
        for (int b = -st.r; b <= st.r; ++b) {
          const double cb = st.first[b + st.r];
          if (cb == 0.0) continue;
          std::vector<double> z(z0);
          z[j] += a * hj;
          z[k] += b * hk;
          const auto x = prop.run(z);
          for (int i = 0; i < n; ++i) acc[i] += ca * cb * x[i];
        }
      }
      for (int i = 0; i < n; ++i) {
        const double v = acc[i] / (st.first_div * st.first_div * hj * hk);
        r.stt[(i * n + j) * n + k] = v;
        r.stt[(i * n + k) * n + j] = v;
      }
    }
  }
  return r;
}

}  // namespace backends
SENS_END_NAMESPACE
