// sens: what every propagation backend builds on: the model's rhs with its controls and
// parameters bound, the adaptive state integration in any scalar, the propagation as a map of its
// inputs for the pointwise derivative schemes (diff/pointwise.hpp), and result scaffolding.
// Backends only; models never include this.
#pragma once

#include <algorithm>
#include <sens/dynamics.hpp>
#include <sens/error.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens/problem.hpp>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

SENS_BEGIN_NAMESPACE

// f(t, x, dxdt) of the model with the controls u and the parameters p held fixed: the callable the
// integrator takes. u may be nullptr for a model without controls. P is double, or S when the
// parameters carry derivative directions (Problem::wrt).
template <class S, class P = double>
struct BoundRhs {
  const Dynamics& d;
  const S* u;
  const P* p;
  void operator()(double t, const S* x, S* dxdt) const { d.rhs(t, x, u, p, dxdt); }
};

// The model's parameters in the scalar S: the ones of wrt (positions into params) from pz, in
// that order (derivative directions), the others constants from params.
template <class S>
void scalar_parameters(const std::vector<double>& params, const std::vector<int>& wrt, const S* pz, S* out) {
  for (std::size_t i = 0; i < params.size(); ++i) out[i] = S(params[i]);
  for (std::size_t k = 0; k < wrt.size(); ++k) out[wrt[k]] = pz[k];
}

// A Result with its shape filled in from the dynamics and the problem.
inline Result make_result(const Dynamics& d, const Problem& p) {
  Result r;
  r.n = d.state_dim();
  r.m = d.control_dim();
  r.q = static_cast<int>(p.wrt.size());
  r.order = p.order;
  r.t0 = p.t0;
  r.tf = p.tf;
  return r;
}

// Throws Error(integration) "<backend>: <what failed, where>" unless the integration succeeded
// (Error(cancelled) when the problem's monitor stopped it).
inline void require_success(std::string_view backend, const IntegrationStats& s, const Problem& p) {
  if (s.status != IntegrationStatus::success) {
    throw IntegrationError(s.status, s.t_end, std::string(backend) + ": " + describe_failure(s, p.t0, p.tf));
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
    if (!erk::detail::observe(inner, tj, hj, x, x_next, 0)) return false;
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

// Adaptive integration of the double state x (n = d.state_dim() values, in/out) from t0 to tf
// through f = BoundRhs<double>: integrate_adaptive(f, n, n, ...) with its argument checks and its
// outcomes, by the model's compiled integration when its Dynamics has one
// (Dynamics::integrate_compiled: the same bits, without an indirect call per stage), by the
// generic driver over f otherwise. obs as for integrate_adaptive (void or bool).
template <class Observer>
IntegrationStats integrate_double(const BoundRhs<double>& f, double t0, double tf, double* x,
                                  const IntegratorOptions& opt, IntegratorWorkspace<double>& ws, Observer& obs) {
  const int n = f.d.state_dim();
  check_integration(n, n, t0, tf, opt);
  const StepObserver erased{[](void* ctx, double t, double h, const double* xj, const double* xn) {
                              return erk::detail::observe(*static_cast<Observer*>(ctx), t, h, xj, xn, 0);
                            },
                            &obs};
  IntegrationStats stats;
  if (f.d.integrate_compiled(t0, tf, x, f.u, f.p, opt, erased, stats)) return stats;
  return integrate_adaptive(f, n, n, t0, tf, x, opt, ws, obs);
}

// Observes accepted steps and fills the states at the requested output times (Problem::times) of
// the same run, without touching its mesh: the state at t_k in (t_j, t_j + h_j] is one extra
// step of the run's method of size t_k - t_j from the accepted point x_j (the state at t_j + h_j itself when
// t_k is that point). Its error is the local error of one step of the method, of the order of the
// tolerance (the outputs equal separate propagations to t_k within it). out[k] holds n scalars.
template <class S, class F>
struct OutputCollector {
  F& f;
  const std::vector<double>& times;
  double dir;
  int n;
  S* out;  // times.size() * n scalars
  Method method;
  std::vector<S> scratch;
  std::size_t next = 0;  // the first time not yet reached

  OutputCollector(F& rhs, const std::vector<double>& t, double direction, int dim, S* outputs, Method m = Method::rk87)
      : f(rhs),
        times(t),
        dir(direction),
        n(dim),
        out(outputs),
        method(m),
        scratch(static_cast<std::size_t>(erk::max_workspace_size(dim))) {}

  // Times equal to t0 are the initial state itself.
  void start(double t0, const S* x0) {
    while (next < times.size() && times[next] == t0) {
      for (int i = 0; i < n; ++i) out[next * n + i] = x0[i];
      ++next;
    }
  }
  void operator()(double tj, double hj, const S* xj, const S* xj1) {
    while (next < times.size() && dir * (times[next] - tj) <= dir * hj) {
      S* target = out + next * n;
      if (times[next] == tj + hj) {
        for (int i = 0; i < n; ++i) target[i] = xj1[i];
      } else {
        S* k = scratch.data();
        f(tj, xj, k);
        with_tableau(method, [&](auto tab) {
          using T = decltype(tab);
          erk::stages<T>(f, n, tj, times[next] - tj, xj, target, k, k + T::stages * n);
        });
      }
      ++next;
    }
  }
};

// Two observers in turn (each may return void or bool; false from either stops).
template <class A, class B>
struct BothObservers {
  A a;
  B& b;
  template <class S>
  bool operator()(double tj, double hj, const S* x, const S* x_next) {
    const bool go_a = erk::detail::observe(a, tj, hj, x, x_next, 0);
    const bool go_b = erk::detail::observe(b, tj, hj, x, x_next, 0);
    return go_a && go_b;
  }
};

// The propagation as a map of its inputs z = (x0 | u | p_wrt) (w = n + m + q) to xf, for the pointwise schemes
// of diff/pointwise.hpp: each call integrates the state in the scalar of its arguments from t0 to
// tf, adaptively (the step control on the real parts reproduces the state-only mesh), or replays
// a recorded mesh (replay()). The first adaptive call records the mesh in the Result when the
// problem asks for it; the step counts are those of the last call, the rhs evaluations of all of
// them. A failed integration does not throw: xf holds the state (with its derivative parts) where
// it stopped, the first failure is kept, and finish() puts it into the Result (status, message,
// t_end), so that a backend returns the partial result up to the failure.
class PropagationMap {
 public:
  PropagationMap(std::string_view backend, const Dynamics& d, const Problem& p, Result& r)
      : m_backend(backend), m_d(d), m_p(p), m_r(r), m_wrt(wrt_indices(d, p)) {}

  [[nodiscard]] int inputs() const { return m_d.state_dim() + m_d.control_dim() + static_cast<int>(m_wrt.size()); }
  // y = (xf | x(t_1) | ... | x(t_K)) for the output times t_k of Problem::times: n (1 + K) values.
  [[nodiscard]] int outputs() const { return m_d.state_dim() * (1 + static_cast<int>(m_p.times.size())); }
  // The output times every call so far has reached (all of them unless an integration failed).
  [[nodiscard]] std::size_t outputs_reached() const { return m_reached; }
  // z0 = (x0 | u | p_wrt) of the problem.
  [[nodiscard]] std::vector<double> nominal_inputs() const {
    std::vector<double> z(m_p.x0);
    z.insert(z.end(), m_p.u.begin(), m_p.u.end());
    for (int k : m_wrt) z.push_back(m_p.params[static_cast<std::size_t>(k)]);
    return z;
  }

  [[nodiscard]] bool failed() const { return m_status != IntegrationStatus::success; }
  // Writes the map's value y = (xf | x(t_1) | ...), its Jacobian (nullptr at order 0) and its
  // second derivatives over the first w2 inputs (nullptr below order 2) into the Result (xf, STM,
  // dxf/du, dxf/dp, STT, d2xf/dz2, the outputs reached), then the outcome (finish()).
  void store(Result& r, const std::vector<double>& y, const std::vector<double>* jac, const std::vector<double>* hess,
             int w2) const;
  // Records the outcome in the Result: status, message and t_end (tf on success).
  void finish(Result& r) const {
    r.status = m_status;
    r.message = m_message;
    r.t_end = failed() ? m_t_end : m_p.tf;
  }

  // From now on, replay the accepted steps (t_j, h_j) instead of adapting.
  void replay(const std::vector<double>* t, const std::vector<double>* h) {
    m_mesh_t = t;
    m_mesh_h = h;
  }

  template <class S>
  void operator()(const S* z, S* xf) {
    const int n = m_d.state_dim(), m = m_d.control_dim();
    const S* u = m > 0 ? z + n : nullptr;
    if (m_wrt.empty()) {
      BoundRhs<S> f{m_d, u, m_p.params.data()};
      integrate(f, z, xf);
    } else if constexpr (std::is_same_v<S, double>) {  // perturbed parameter values (differences)
      std::vector<double> ps(m_p.params);
      scalar_parameters(m_p.params, m_wrt, z + n + m, ps.data());
      BoundRhs<S> f{m_d, u, ps.data()};
      integrate(f, z, xf);
    } else {  // parameters carrying derivative directions
      std::vector<S> ps(m_p.params.size());
      scalar_parameters(m_p.params, m_wrt, z + n + m, ps.data());
      BoundRhs<S, S> f{m_d, u, ps.data()};
      integrate(f, z, xf);
    }
  }

 private:
  // The adaptive run: the double state of a BoundRhs<double> through integrate_double (the
  // model's compiled integration), every other scalar through integrate_adaptive.
  template <class S, class F, class Observer>
  IntegrationStats adaptive(F& f, S* xf, IntegratorWorkspace<S>& ws, Observer& obs) {
    if constexpr (std::is_same_v<F, BoundRhs<double>>) {
      return integrate_double(f, m_p.t0, m_p.tf, xf, m_p.integrator, ws, obs);
    } else {
      return integrate_adaptive(f, m_d.state_dim(), m_d.state_dim(), m_p.t0, m_p.tf, xf, m_p.integrator, ws, obs);
    }
  }

  template <class S, class F>
  void integrate(F& f, const S* z, S* y) {
    const int n = m_d.state_dim();
    S* xf = y;
    for (int i = 0; i < n; ++i) xf[i] = z[i];
    OutputCollector<S, F> outputs(f, m_p.times, m_p.tf >= m_p.t0 ? 1.0 : -1.0, n, y + n, m_p.integrator.method);
    for (std::size_t k = 0; k < m_p.times.size() * static_cast<std::size_t>(n); ++k) y[n + k] = S(0.0);
    if (m_status == IntegrationStatus::cancelled) {  // asked to stop: no further passes
      m_reached = 0;
      return;
    }
    outputs.start(m_p.t0, z);
    IntegratorWorkspace<S> ws(n);
    IntegrationStats stats;
    if (m_mesh_t != nullptr) {
      auto obs = monitored(m_p, BothObservers<erk::NoObserver, OutputCollector<S, F>>{{}, outputs});
      stats = integrate_on_mesh(f, n, m_mesh_t->data(), m_mesh_h->data(), static_cast<long>(m_mesh_t->size()), xf, ws,
                                obs, m_p.integrator.compensated, m_p.integrator.method);
    } else if (m_p.record_mesh && !m_recorded) {
      auto obs =
          monitored(m_p, BothObservers<MeshRecorder, OutputCollector<S, F>>{{&m_r.mesh_t, &m_r.mesh_h}, outputs});
      stats = adaptive(f, xf, ws, obs);
      m_recorded = true;
    } else {
      auto obs = monitored(m_p, BothObservers<erk::NoObserver, OutputCollector<S, F>>{{}, outputs});
      stats = adaptive(f, xf, ws, obs);
    }
    m_reached = std::min(m_reached, outputs.next);
    if (stats.status != IntegrationStatus::success && m_status == IntegrationStatus::success) {
      m_status = stats.status;
      m_t_end = stats.t_end;
      m_message = m_backend + ": " + describe_failure(stats, m_p.t0, m_p.tf);
    }
    m_r.steps = stats.steps;
    m_r.rejected_steps = stats.rejected_steps;
    m_r.rhs_evaluations += stats.rhs_evaluations;
  }

 private:
  std::string m_backend;
  const Dynamics& m_d;
  const Problem& m_p;
  Result& m_r;
  std::vector<int> m_wrt;
  std::size_t m_reached = static_cast<std::size_t>(-1);
  IntegrationStatus m_status = IntegrationStatus::success;
  double m_t_end = 0.0;
  std::string m_message;
  const std::vector<double>* m_mesh_t = nullptr;
  const std::vector<double>* m_mesh_h = nullptr;
  bool m_recorded = false;
};

// Splits a Jacobian of n states over z = (x0 | u | p_wrt) (n x w, row-major, rows `jac`..) into
// the STM (first n columns), dxf/du and dxf/dp of `target` (a Result or one of its Outputs).
template <class T>
void store_jacobian_into(T& target, int n, int m, int q, const double* jac) {
  const int w = n + m + q;
  target.stm.resize(static_cast<std::size_t>(n) * n);
  target.dxf_du.resize(static_cast<std::size_t>(n) * m);
  target.dxf_dp.resize(static_cast<std::size_t>(n) * q);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) target.stm[i * n + j] = jac[i * w + j];
    for (int j = 0; j < m; ++j) target.dxf_du[i * m + j] = jac[i * w + n + j];
    for (int j = 0; j < q; ++j) target.dxf_dp[i * q + j] = jac[i * w + n + m + j];
  }
}

// The STT (the x0 block) out of a Hessian of n states over the first w2 >= n inputs
// (n x w2 x w2), and d2xf_dz2 when it covers all of z and there is more than x0 in it.
template <class T>
void store_hessian_into(T& target, int n, int m, int q, const double* hess, int w2) {
  const std::size_t block = static_cast<std::size_t>(n) * w2 * w2;
  if (w2 == n + m + q && w2 > n) target.d2xf_dz2.assign(hess, hess + block);
  target.stt.resize(static_cast<std::size_t>(n) * n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        target.stt[(static_cast<std::size_t>(i) * n + j) * n + k] =
            hess[(static_cast<std::size_t>(i) * w2 + j) * w2 + k];
}

inline void store_jacobian(Result& r, const std::vector<double>& jac) {
  store_jacobian_into(r, r.n, r.m, r.q, jac.data());
}

// The inputs whose second derivatives a backend should form: all of z = (x0 | u | p_wrt) (when
// that is x0 alone, the STT is all there is).
inline int second_order_inputs(const Result& r) { return r.n + r.m + r.q; }

inline void store_hessian(Result& r, const std::vector<double>& hess, int w2) {
  store_hessian_into(r, r.n, r.m, r.q, hess.data(), w2);
}

// The outputs along the way (Problem::times) from the rows after xf of the map's value y, its
// Jacobian jac (n_out x w) and, order 2, its Hessian hess (n_out x w2 x w2; nullptr otherwise):
// one Output per time reached.
inline void store_outputs(Result& r, const Problem& p, std::size_t reached, const std::vector<double>& y,
                          const std::vector<double>* jac, const std::vector<double>* hess, int w2) {
  const int n = r.n, w = r.n + r.m + r.q;
  r.outputs.clear();
  for (std::size_t k = 0; k < std::min(reached, p.times.size()); ++k) {
    Output o;
    o.t = p.times[k];
    const std::size_t row = (k + 1) * static_cast<std::size_t>(n);
    o.xf.assign(y.begin() + static_cast<long>(row), y.begin() + static_cast<long>(row + n));
    if (jac != nullptr && p.order >= 1) store_jacobian_into(o, n, r.m, r.q, jac->data() + row * w);
    if (hess != nullptr && p.order >= 2)
      store_hessian_into(o, n, r.m, r.q, hess->data() + row * static_cast<std::size_t>(w2) * w2, w2);
    r.outputs.push_back(std::move(o));
  }
}

inline void PropagationMap::store(Result& r, const std::vector<double>& y, const std::vector<double>* jac,
                                  const std::vector<double>* hess, int w2) const {
  r.xf.assign(y.begin(), y.begin() + r.n);
  if (jac != nullptr) store_jacobian(r, *jac);
  if (hess != nullptr) store_hessian(r, *hess, w2);
  store_outputs(r, m_p, m_reached, y, jac, hess, w2);
  finish(r);
}

SENS_END_NAMESPACE
