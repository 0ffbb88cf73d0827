// sens: what every propagation backend builds on: the model's rhs with its controls and
// parameters bound, the adaptive state integration in any scalar, the propagation as a map of its
// inputs for the pointwise derivative schemes (diff/pointwise.hpp), and result scaffolding.
// Backends only; models never include this.
#pragma once

#include <sens/dynamics.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/integrator/rk87.hpp>
#include <sens/problem.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

SENS_BEGIN_NAMESPACE

// f(t, x, dxdt) of the model with the controls u and the parameters p held fixed: the callable the
// integrator takes. u may be nullptr for a model without controls.
template <class S>
struct BoundRhs {
  const Dynamics& d;
  const S* u;
  const double* p;
  void operator()(double t, const S* x, S* dxdt) const { d.rhs(t, x, u, p, dxdt); }
};

// A Result with its shape filled in from the dynamics and the problem.
inline Result make_result(const Dynamics& d, const Problem& p) {
  Result r;
  r.n = d.state_dim();
  r.m = d.control_dim();
  r.order = p.order;
  r.t0 = p.t0;
  r.tf = p.tf;
  return r;
}

// Throws Error(integration) "<backend>: <what failed, where>" unless the integration succeeded
// (Error(cancelled) when the problem's monitor stopped it).
inline void require_success(std::string_view backend, const IntegrationStats& s, const Problem& p) {
  if (s.status != IntegrationStatus::success) {
    throw Error(s.status == IntegrationStatus::cancelled ? ErrorKind::cancelled : ErrorKind::integration,
                std::string(backend) + ": " + describe_failure(s, p.t0, p.tf));
  }
}

// An observer of accepted steps that also reports to the problem's monitor every
// `monitor_interval` steps, and stops the integration when the monitor says so. Wraps the
// backend's own observer (NoObserver when it has none).
inline constexpr long monitor_interval = 64;
template <class Inner>
struct Monitored {
  const Problem& p;
  Inner inner;
  long steps = 0;
  template <class S>
  bool operator()(double tj, double hj, const S* x, const S* x_next) {
    if (!rk87::detail::observe(inner, tj, hj, x, x_next, 0)) return false;
    ++steps;
    return p.monitor == nullptr || steps % monitor_interval != 0 || p.monitor->progress(tj + hj, p.t0, p.tf, steps);
  }
};
template <class Inner>
Monitored<Inner> monitored(const Problem& p, Inner inner) {
  return Monitored<Inner>{p, std::move(inner)};
}

// The accepted steps of an adaptive run: t_j and h_j, for replay on a frozen mesh.
struct MeshRecorder {
  std::vector<double>* t;
  std::vector<double>* h;
  template <class S>
  void operator()(double tj, double hj, const S*, const S*) const {
    t->push_back(tj);
    h->push_back(hj);
  }
};

// Adaptive integration of `size` scalars S from p.t0 to p.tf with step control on the first n_err,
// recording the mesh into r when the problem asks for it.
template <class S, class Rhs>
IntegrationStats integrate_state(Rhs& f, int size, int n_err, const Problem& p, S* x, Result& r) {
  Rk87Workspace<S> ws(size);
  if (p.record_mesh) {
    auto obs = monitored(p, MeshRecorder{&r.mesh_t, &r.mesh_h});
    return rk87_integrate(f, size, n_err, p.t0, p.tf, x, p.integrator, ws, obs);
  }
  auto obs = monitored(p, rk87::NoObserver{});
  return rk87_integrate(f, size, n_err, p.t0, p.tf, x, p.integrator, ws, obs);
}

// The propagation as a map of its inputs z = (x0 | u) (w = n + m) to xf, for the pointwise schemes
// of diff/pointwise.hpp: each call integrates the state in the scalar of its arguments from t0 to
// tf, adaptively (the step control on the real parts reproduces the state-only mesh), or replays
// a recorded mesh (replay()). The first adaptive call records the mesh in the Result when the
// problem asks for it; the step counts are those of the last call, the rhs evaluations of all of
// them. A failed integration throws Error(integration) naming the backend and where it stopped.
class PropagationMap {
 public:
  PropagationMap(std::string_view backend, const Dynamics& d, const Problem& p, Result& r)
      : m_backend(backend), m_d(d), m_p(p), m_r(r) {}

  [[nodiscard]] int inputs() const { return m_d.state_dim() + m_d.control_dim(); }
  [[nodiscard]] int outputs() const { return m_d.state_dim(); }
  // z0 = (x0 | u) of the problem.
  [[nodiscard]] std::vector<double> nominal_inputs() const {
    std::vector<double> z(m_p.x0);
    z.insert(z.end(), m_p.u.begin(), m_p.u.end());
    return z;
  }

  // From now on, replay the accepted steps (t_j, h_j) instead of adapting.
  void replay(const std::vector<double>* t, const std::vector<double>* h) {
    m_mesh_t = t;
    m_mesh_h = h;
  }

  template <class S>
  void operator()(const S* z, S* xf) {
    const int n = m_d.state_dim(), m = m_d.control_dim();
    for (int i = 0; i < n; ++i) xf[i] = z[i];
    BoundRhs<S> f{m_d, m > 0 ? z + n : nullptr, m_p.params.data()};
    Rk87Workspace<S> ws(n);
    IntegrationStats stats;
    if (m_mesh_t != nullptr) {
      stats =
          rk87_integrate_on_mesh(f, n, m_mesh_t->data(), m_mesh_h->data(), static_cast<long>(m_mesh_t->size()), xf, ws);
      if (stats.status == IntegrationStatus::success && m_p.monitor != nullptr &&
          !m_p.monitor->progress(stats.t_end, m_p.t0, m_p.tf, stats.steps))
        stats.status = IntegrationStatus::cancelled;
    } else if (m_p.record_mesh && !m_recorded) {
      auto obs = monitored(m_p, MeshRecorder{&m_r.mesh_t, &m_r.mesh_h});
      stats = rk87_integrate(f, n, n, m_p.t0, m_p.tf, xf, m_p.integrator, ws, obs);
      m_recorded = true;
    } else {
      auto obs = monitored(m_p, rk87::NoObserver{});
      stats = rk87_integrate(f, n, n, m_p.t0, m_p.tf, xf, m_p.integrator, ws, obs);
    }
    require_success(m_backend, stats, m_p);
    m_r.steps = stats.steps;
    m_r.rejected_steps = stats.rejected_steps;
    m_r.rhs_evaluations += stats.rhs_evaluations;
  }

 private:
  std::string m_backend;
  const Dynamics& m_d;
  const Problem& m_p;
  Result& m_r;
  const std::vector<double>* m_mesh_t = nullptr;
  const std::vector<double>* m_mesh_h = nullptr;
  bool m_recorded = false;
};

// Splits the Jacobian of xf over z = (x0 | u) (n x w) into the STM (first n columns) and dxf/du.
inline void store_jacobian(Result& r, const std::vector<double>& jac) {
  const int n = r.n, m = r.m, w = n + m;
  r.stm.resize(static_cast<std::size_t>(n) * n);
  r.dxf_du.resize(static_cast<std::size_t>(n) * m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) r.stm[i * n + j] = jac[i * w + j];
    for (int j = 0; j < m; ++j) r.dxf_du[i * m + j] = jac[i * w + n + j];
  }
}

// The STT (the x0 block) out of the Hessian of xf over the first w2 >= n inputs (n x w2 x w2).
inline void store_hessian(Result& r, const std::vector<double>& hess, int w2) {
  const int n = r.n;
  r.stt.resize(static_cast<std::size_t>(n) * n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        r.stt[(static_cast<std::size_t>(i) * n + j) * n + k] = hess[(static_cast<std::size_t>(i) * w2 + j) * w2 + k];
}

SENS_END_NAMESPACE
