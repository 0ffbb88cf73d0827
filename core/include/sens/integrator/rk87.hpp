// sens: the host driver of the adaptive embedded Runge-Kutta integrator: argument checks, the
// workspace, and the entry points every CPU backend calls. The method is chosen at run time by
// IntegratorOptions::method (Prince-Dormand RK8(7)13M, the default, or Verner 9(8)); the entry
// points dispatch to the arithmetic compiled for its tableau (with_tableau, methods.hpp). The
// arithmetic itself (stages, error norm, step-size control, outcomes) is in rk87_core.hpp, the one
// source shared with the device code; its opening comment documents the methods and the outcomes.
//
// S is double, std::complex<double>, sens::Dual<N>, sens::HyperDual<N> or sens::HyperPair (any
// type with + and double * works, through the operator path). The right-hand side is any callable
// f(double t, const S* x, S* dxdt).
#pragma once

#include <cmath>
#include <limits>
#include <sens/config.hpp>
#include <sens/integrator/methods.hpp>
#include <sens/integrator/options.hpp>
#include <sens/integrator/rk87_core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE

// Buffers of one integration, for any method: the stage derivatives k[s][0..n) (13 for RK8(7)13M,
// 16 for Verner 9(8)), the stage state, two state buffers and two compensation buffers the driver
// swaps between steps (rk87::max_workspace_size). resize(n) allocates only when n exceeds the
// capacity.
template <class S>
class Rk87Workspace {
 public:
  Rk87Workspace() = default;
  explicit Rk87Workspace(int n) { resize(n); }

  void resize(int n) {
    if (n < 0)
      throw std::invalid_argument("sens::Rk87Workspace::resize: n must be >= 0, but a value of " + std::to_string(n) +
                                  " was detected instead");
    const std::size_t need = static_cast<std::size_t>(rk87::max_workspace_size(n));
    if (need > m_buf.size()) m_buf.resize(need);
    m_n = n;
  }
  [[nodiscard]] int size() const { return m_n; }
  [[nodiscard]] S* data() { return m_buf.data(); }

  // Stage s (0..stages-1) derivative, stored contiguously: k(s) == k(0) + s * size().
  S* k(int s) { return m_buf.data() + static_cast<std::size_t>(s) * m_n; }
  const S* k(int s) const { return m_buf.data() + static_cast<std::size_t>(s) * m_n; }
  // The stage state of a step of method m (right after its stages).
  S* stage_state(Method m = Method::rk87) {
    return with_tableau(m, [&](auto tab) { return k(decltype(tab)::stages); });
  }

 private:
  int m_n = 0;
  std::vector<S> m_buf;
};

namespace detail {

inline void rk87_validate(int n, int n_err, double t0, double tf, const IntegratorOptions& opt) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("sens::rk87_integrate: " + what); };
  auto num = [](double v) { return std::to_string(v); };
  if (n < 1) fail("n must be >= 1, but a value of " + std::to_string(n) + " was detected instead");
  if (n_err < 1 || n_err > n)
    fail("n_err must be in the [1, " + std::to_string(n) + "] range, but a value of " + std::to_string(n_err) +
         " was detected instead");
  if (!std::isfinite(t0) || !std::isfinite(tf))
    fail("t0 and tf must be finite, but t0 = " + num(t0) + " and tf = " + num(tf) + " were given");
  if (!(opt.rtol >= 0.0) || !(opt.atol >= 0.0) || !(opt.rtol + opt.atol > 0.0))
    fail("rtol and atol must be >= 0 and not both 0, but rtol = " + num(opt.rtol) + " and atol = " + num(opt.atol) +
         " were given");
  if (opt.max_steps < 1)
    fail("max_steps must be >= 1, but a value of " + std::to_string(opt.max_steps) + " was detected instead");
  if (!(opt.min_step >= 0.0))
    fail("min_step must be >= 0, but a value of " + num(opt.min_step) + " was detected instead");
  if (!(opt.max_step >= 0.0))
    fail("max_step must be >= 0, but a value of " + num(opt.max_step) + " was detected instead");
  if (!(opt.initial_step >= 0.0))
    fail("initial_step must be >= 0 (a magnitude), but a value of " + num(opt.initial_step) + " was detected instead");
  if (!(opt.safety > 0.0 && opt.safety <= 1.0))
    fail("safety must be in the (0, 1] range, but a value of " + num(opt.safety) + " was detected instead");
  if (!(opt.fac_min > 0.0 && opt.fac_min <= 1.0))
    fail("fac_min must be in the (0, 1] range, but a value of " + num(opt.fac_min) + " was detected instead");
  if (!(opt.fac_max >= 1.0)) fail("fac_max must be >= 1, but a value of " + num(opt.fac_max) + " was detected instead");
  if (!is_valid(opt.method))
    fail("method must be one of " + method_names_text() + ", but the value " +
         std::to_string(static_cast<int>(opt.method)) + " was detected instead");
}

}  // namespace detail

// One step of the method opt.method from (t, x) with signed step h: writes the propagated solution
// to x_new and, when err_out != nullptr, the scaled error norm (rk87_core.hpp) over the first n_err
// components.
// Returns false (and *err_out = NaN) if the new state or the derivative at (t, x) has a non-finite
// real part; x_new is then unspecified. Requires ws.size() >= n; x_new must not alias x or the
// workspace.
template <class S, class Rhs>
bool rk87_step(Rhs& f, int n, double t, double h, const S* x, S* x_new, int n_err, const IntegratorOptions& opt,
               double* err_out, Rk87Workspace<S>& ws) {
  return with_tableau(opt.method, [&](auto tab) {
    using T = decltype(tab);
    f(t, x, ws.k(0));
    bool ok = rk87::detail::values_finite(n, ws.k(0));
    if (ok) {
      rk87::stages<T>(f, n, t, h, x, x_new, ws.k(0), ws.k(T::stages));
      ok = rk87::detail::values_finite(n, x_new);
    }
    if (err_out != nullptr)
      *err_out =
          ok ? rk87::error_norm<T>(n, n_err, h, x, x_new, ws.k(0), opt) : std::numeric_limits<double>::quiet_NaN();
    return ok;
  });
}

// Adaptive integration of x (n components, in/out) from t0 to tf (tf < t0 integrates backwards;
// tf == t0 returns at once with 0 steps). Step-size control uses the real parts of the first n_err
// components. obs(double t_j, double h_j, const S* x_j, const S* x_j_plus_1) is called after each
// accepted step, x_j being the state at the start of the step; the pointers are valid during the
// call only; it may return false to stop the integration there. Throws std::invalid_argument on
// invalid arguments; numerical outcomes are reported in the returned stats (rk87_core.hpp).
template <class S, class Rhs, class Observer>
IntegrationStats rk87_integrate(Rhs& f, int n, int n_err, double t0, double tf, S* x, const IntegratorOptions& opt,
                                Rk87Workspace<S>& ws, Observer&& obs) {
  detail::rk87_validate(n, n_err, t0, tf, opt);
  ws.resize(n);
  return with_tableau(opt.method, [&](auto tab) {
    return rk87::integrate<decltype(tab)>(f, n, n_err, t0, tf, x, opt, ws.data(), obs);
  });
}

template <class S, class Rhs>
IntegrationStats rk87_integrate(Rhs& f, int n, int n_err, double t0, double tf, S* x, const IntegratorOptions& opt,
                                Rk87Workspace<S>& ws) {
  rk87::NoObserver none;
  return rk87_integrate(f, n, n_err, t0, tf, x, opt, ws, none);
}

// Replays a recorded mesh: step j goes from t[j] with signed size h[j], j = 0..m-1, with no step
// control (used by finite differences on a frozen mesh, and to recompute a trajectory bit for bit:
// `compensated` and `method` must then be the IntegratorOptions::compensated and ::method of the
// recorded run).
// Stops with non_finite (t_end = t[j], x = the state at t[j]) if a derivative is not finite;
// otherwise t_end = t[m-1] + h[m-1].
template <class S, class Rhs>
IntegrationStats rk87_integrate_on_mesh(Rhs& f, int n, const double* t, const double* h, long m, S* x,
                                        Rk87Workspace<S>& ws, bool compensated = true, Method method = Method::rk87) {
  if (n < 1)
    throw std::invalid_argument("sens::rk87_integrate_on_mesh: n must be >= 1, but a value of " + std::to_string(n) +
                                " was detected instead");
  if (m < 0)
    throw std::invalid_argument("sens::rk87_integrate_on_mesh: m must be >= 0, but a value of " + std::to_string(m) +
                                " was detected instead");
  ws.resize(n);
  return with_tableau(method, [&](auto tab) {
    return rk87::integrate_on_mesh<decltype(tab)>(f, n, t, h, m, x, ws.data(), compensated);
  });
}

// The same with an observer of the replayed steps (it may return false to stop: cancelled).
template <class S, class Rhs, class Observer>
IntegrationStats rk87_integrate_on_mesh(Rhs& f, int n, const double* t, const double* h, long m, S* x,
                                        Rk87Workspace<S>& ws, Observer&& obs, bool compensated = true,
                                        Method method = Method::rk87) {
  if (n < 1 || m < 0)
    throw std::invalid_argument("sens::rk87_integrate_on_mesh: n must be >= 1 and m >= 0, but n = " +
                                std::to_string(n) + " and m = " + std::to_string(m) + " were given");
  ws.resize(n);
  return with_tableau(method, [&](auto tab) {
    return rk87::integrate_on_mesh<decltype(tab)>(f, n, t, h, m, x, ws.data(), obs, compensated);
  });
}

SENS_END_NAMESPACE
