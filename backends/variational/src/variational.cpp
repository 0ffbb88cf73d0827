#include <sens/backend_support.hpp>
#include <sens/backends/dual.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/variational.hpp>
#include <sens/diff/pointwise.hpp>
#include <sens/error.hpp>
#include <type_traits>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::variational {

namespace {

constexpr int tri(int w) { return w * (w + 1) / 2; }

// Augmented state of rhs=explicit: y = [x (n) | Phi (n x w, row-major) | Psi (n x w(w+1)/2, each
// row the upper triangle packed as HyperDual::h)], w = n + m + q over z = (x, u, p_wrt): the
// controls and the wrt parameters are the constant inputs.
struct Layout {
  int n, m, q, w, order;
  [[nodiscard]] int phi() const { return n; }
  [[nodiscard]] int psi() const { return n + n * w; }
  [[nodiscard]] int size() const { return order == 1 ? n + n * w : n + n * w + n * tri(w); }
};

// The right-hand side of Eq. 2-3 on the flat augmented state: f_z and f_zz formed by the pointwise
// schemes (identity seeding, diff/pointwise.hpp), then products with the extended map
// E = [Phi_z; 0 I] (w x w), since dz/dz0 of the constant controls is [0 I].
class ExplicitRhs {
 public:
  ExplicitRhs(const Dynamics& dyn, Layout layout, const Problem& problem)
      : m_d(dyn),
        m_l(layout),
        m_problem(problem),
        m_wrt(wrt_indices(dyn, problem)),
        m_z(static_cast<std::size_t>(layout.w)),
        m_fz(static_cast<std::size_t>(layout.n) * layout.w),
        m_fzz(static_cast<std::size_t>(layout.n) * layout.w * layout.w),
        m_e(static_cast<std::size_t>(layout.w) * layout.w),
        m_mat(static_cast<std::size_t>(layout.w) * layout.w) {}

  void operator()(double t, const double* y, double* dy) {
    const int n = m_l.n, w = m_l.w;
    const int m = m_l.m;
    for (int j = 0; j < n; ++j) m_z[j] = y[j];
    for (int j = 0; j < m; ++j) m_z[n + j] = m_problem.u[j];
    for (int k = 0; k < m_l.q; ++k) m_z[n + m + k] = m_problem.params[m_wrt[k]];
    auto f = [&](const auto* z, auto* out) {
      using S = std::remove_cv_t<std::remove_reference_t<decltype(*z)>>;
      if (m_l.q == 0) {
        m_d.rhs(t, z, z + n, m_problem.params.data(), out);
      } else {
        diff::detail::Scratch<S> ps(m_problem.params.size());
        scalar_parameters(m_problem.params, m_wrt, z + n + m, ps.data());
        m_d.rhs(t, z, z + n, static_cast<const S*>(ps.data()), out);
      }
    };
    if (m_l.order == 1) {
      diff::dual_jacobian(f, w, n, m_z.data(), dy, m_fz.data());
    } else {
      diff::hyperdual_hessian(f, w, n, m_z.data(), dy, m_fz.data(), m_fzz.data());
    }
    const double* phi = y + m_l.phi();
    for (int a = 0; a < w; ++a)
      for (int j = 0; j < w; ++j) m_e[a * w + j] = a < n ? phi[a * w + j] : (a == j ? 1.0 : 0.0);
    // Eq. 2: dPhi_z/dt = f_z E.
    double* dphi = dy + m_l.phi();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < w; ++j) {
        double s = 0.0;
        for (int a = 0; a < w; ++a) s += m_fz[i * w + a] * m_e[a * w + j];
        dphi[i * w + j] = s;
      }
    if (m_l.order < 2) return;
    // Eq. 3: dPsi_ijk/dt = sum_l f_x,il Psi_ljk + sum_ab f_zz,iab E_aj E_bk (controls have no Psi).
    const int T = tri(w);
    const double* psi = y + m_l.psi();
    double* dpsi = dy + m_l.psi();
    for (int i = 0; i < n; ++i) {
      const double* H = &m_fzz[static_cast<std::size_t>(i) * w * w];
      for (int a = 0; a < w; ++a)
        for (int k = 0; k < w; ++k) {
          double s = 0.0;
          for (int b = 0; b < w; ++b) s += H[a * w + b] * m_e[b * w + k];
          m_mat[a * w + k] = s;
        }
      for (int j = 0; j < w; ++j)
        for (int k = j; k < w; ++k) {
          double s = 0.0;
          for (int a = 0; a < w; ++a) s += m_e[a * w + j] * m_mat[a * w + k];
          for (int l = 0; l < n; ++l) s += m_fz[i * w + l] * psi[l * T + sym_index(j, k, w)];
          dpsi[i * T + sym_index(j, k, w)] = s;
        }
    }
  }

 private:
  const Dynamics& m_d;
  Layout m_l;
  const Problem& m_problem;
  std::vector<int> m_wrt;
  std::vector<double> m_z, m_fz, m_fzz, m_e, m_mat;
};

// The state and its derivatives out of the augmented state y (see Layout) into a Result or Output.
template <class T>
void extract(const Layout& L, const double* y, T& target) {
  target.xf.assign(y, y + L.n);
  store_jacobian_into(target, L.n, L.m, L.q, y + L.phi());
  if (L.order == 2) {
    const int T2 = tri(L.w);
    std::vector<double> hess(static_cast<std::size_t>(L.n) * L.w * L.w);
    for (int i = 0; i < L.n; ++i)
      for (int j = 0; j < L.w; ++j)
        for (int k = 0; k < L.w; ++k)
          hess[(static_cast<std::size_t>(i) * L.w + j) * L.w + k] = y[L.psi() + i * T2 + sym_index(j, k, L.w)];
    store_hessian_into(target, L.n, L.m, L.q, hess.data(), L.w);
  }
}

Result run_explicit(const Dynamics& d, const Problem& p) {
  const int q = static_cast<int>(p.wrt.size());
  const Layout L{d.state_dim(), d.control_dim(), q, d.state_dim() + d.control_dim() + q, p.order};
  Result r = make_result(d, p);
  std::vector<double> y(static_cast<std::size_t>(L.size()), 0.0);
  for (int i = 0; i < L.n; ++i) y[i] = p.x0[i];
  for (int i = 0; i < L.n; ++i) y[L.phi() + i * L.w + i] = 1.0;  // Phi(t0) = [I 0], Psi(t0) = 0
  ExplicitRhs rhs(d, L, p);
  // Outputs along the way: the augmented state at each requested time, from the same run.
  std::vector<double> out(p.times.size() * static_cast<std::size_t>(L.size()));
  OutputCollector<double, ExplicitRhs> collector(rhs, p.times, p.tf >= p.t0 ? 1.0 : -1.0, L.size(), out.data(),
                                                 p.integrator.method);
  collector.start(p.t0, y.data());
  IntegratorWorkspace<double> ws(L.size());
  IntegrationStats stats;
  if (p.record_mesh) {
    auto obs = monitored(
        p, BothObservers<MeshRecorder, OutputCollector<double, ExplicitRhs>>{{&r.mesh_t, &r.mesh_h}, collector});
    stats = integrate_adaptive(rhs, L.size(), L.n, p.t0, p.tf, y.data(), p.integrator, ws, obs);
  } else {
    auto obs = monitored(p, BothObservers<erk::NoObserver, OutputCollector<double, ExplicitRhs>>{{}, collector});
    stats = integrate_adaptive(rhs, L.size(), L.n, p.t0, p.tf, y.data(), p.integrator, ws, obs);
  }
  if (stats.status != IntegrationStatus::success) {  // the partial result: state and derivatives at t_end
    r.status = stats.status;
    r.message = std::string(variational::name) + ": " + describe_failure(stats, p.t0, p.tf);
  }
  r.t_end = stats.t_end;
  r.steps = stats.steps;
  r.rejected_steps = stats.rejected_steps;
  r.rhs_evaluations = stats.rhs_evaluations;
  extract(L, y.data(), r);
  for (std::size_t k = 0; k < collector.next; ++k) {
    Output o;
    o.t = p.times[k];
    extract(L, out.data() + k * static_cast<std::size_t>(L.size()), o);
    r.outputs.push_back(std::move(o));
  }
  return r;
}

class Backend final : public SensitivityBackend {
 public:
  Backend()
      : SensitivityBackend({variational::name,
                            variational::description,
                            {0, 1, 2},
                            true,
                            {{"rhs", "explicit",
                              "explicit: Eq. 2-3 integrated in doubles, with f_z (and f_zz) formed at each "
                              "evaluation and contracted with the STM (and STT): shares no derivative propagation "
                              "with `dual`, `hyperdual`, `parallel` or `cuda`, the reference of `sens validate`; "
                              "directional: the right-hand sides as one dual / hyper-dual evaluation seeded with "
                              "(Phi, Psi), the arithmetic of `dual` and `hyperdual` (bit for bit, faster)"}},
                            true,
                            true}) {}

  Result run(const Dynamics& d, const Problem& p) const override {
    const OptionValues opts(*this, p.options);
    const bool explicit_rhs = opts.choice("rhs", {"directional", "explicit"}) == "explicit";
    if (p.order >= 1 && explicit_rhs) return run_explicit(d, p);
    // rhs=directional: the forward-mode propagation of `dual` (order 1) and `hyperdual` (order 2),
    // the same compiled code; order 0 is the state alone.
    if (p.order == 1) return dual::propagate_in_duals(variational::name, d, p);
    if (p.order == 2) return hyperdual::propagate_in_hyperduals(variational::name, d, p);
    Result r = make_result(d, p);
    PropagationMap map(variational::name, d, p, r);
    const std::vector<double> z = map.nominal_inputs();
    std::vector<double> y(static_cast<std::size_t>(map.outputs()));
    map(z.data(), y.data());
    map.store(r, y, nullptr, nullptr, map.inputs());
    return r;
  }
};

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace backends::variational
SENS_END_NAMESPACE
