// sens: the host's entry points to the adaptive embedded Runge-Kutta integrator (erk.hpp): the
// argument checks, the workspace, and the functions every CPU backend calls. The method is chosen
// at run time by IntegratorOptions::method (Prince-Dormand RK8(7)13M, the default, or Verner
// 9(8)); each entry point dispatches to the arithmetic compiled for its tableau (with_tableau,
// methods.hpp). The arithmetic itself (stepper.hpp, controller.hpp, driver.hpp) is the one source
// shared with the device code; driver.hpp documents the outcomes.
//
// S is double, std::complex<double>, sens::Dual<N>, sens::HyperDual<N> or sens::HyperPair (any
// type with + and double * works, through the operator path). The right-hand side is any callable
// f(double t, const S* x, S* dxdt).
#pragma once

#include <limits>
#include <sens/config.hpp>
#include <sens/error.hpp>
#include <sens/integrator/erk.hpp>
#include <sens/integrator/methods.hpp>
#include <sens/integrator/options.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE

// Buffers of one integration, for any method: the stage derivatives k[s][0..n) (13 for RK8(7)13M,
// 16 for Verner 9(8)), the stage state, two state buffers and two compensation buffers the driver
// swaps between steps (erk::max_workspace_size). resize(n) allocates only when n exceeds the
// capacity.
template <class S>
class IntegratorWorkspace {
 public:
  IntegratorWorkspace() = default;
  explicit IntegratorWorkspace(int n) { resize(n); }

  void resize(int n) {
    if (n < 0)
      throw Error(ErrorKind::invalid_input, "sens::IntegratorWorkspace::resize: n must be >= 0, but a value of " +
                                                std::to_string(n) + " was detected instead");
    const std::size_t need = static_cast<std::size_t>(erk::max_workspace_size(n));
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

// The one rule for IntegratorOptions, which every entry point applies (sens::validate for a
// propagation, integrate_adaptive here, the GPU batch): rtol and atol finite and >= 0 and not
// both 0 (a pure relative or a pure absolute tolerance is allowed), max_steps >= 1, min_step,
// max_step and initial_step finite and >= 0 (0: none), safety and fac_min in (0, 1], fac_max
// finite and >= 1, a known method. Throws Error(invalid_input) naming the first bad value.
void check_integrator_options(const IntegratorOptions& opt);

// check_integrator_options, and n >= 1, n_err in [1, n], t0 and tf finite: what
// integrate_adaptive refuses. Throws Error(invalid_input) naming the first bad value.
void check_integration(int n, int n_err, double t0, double tf, const IntegratorOptions& opt);

// An integration's outcome as words, e.g. "step-size underflow at t = 1.2345 (step 1e-12) while
// integrating from 0 to 100".
[[nodiscard]] std::string describe_failure(const IntegrationStats& stats, double t0, double tf);

// One step of the method opt.method from (t, x) with signed step h: writes the propagated solution
// to x_new and, when err_out != nullptr, the scaled error norm (stepper.hpp) over the first n_err
// components.
// Returns false (and *err_out = NaN) if the new state or the derivative at (t, x) has a non-finite
// real part; x_new is then unspecified. Requires ws.size() >= n; x_new must not alias x or the
// workspace.
template <class S, class Rhs>
bool do_step(Rhs& f, int n, double t, double h, const S* x, S* x_new, int n_err, const IntegratorOptions& opt,
             double* err_out, IntegratorWorkspace<S>& ws) {
  return with_tableau(opt.method, [&](auto tab) {
    using T = decltype(tab);
    f(t, x, ws.k(0));
    bool ok = erk::detail::values_finite(n, ws.k(0));
    if (ok) {
      erk::stages<T>(f, n, t, h, x, x_new, ws.k(0), ws.k(T::stages));
      ok = erk::detail::values_finite(n, x_new);
    }
    if (err_out != nullptr)
      *err_out =
          ok ? erk::error_norm<T>(n, n_err, h, x, x_new, ws.k(0), opt) : std::numeric_limits<double>::quiet_NaN();
    return ok;
  });
}

// Adaptive integration of x (n components, in/out) from t0 to tf (tf < t0 integrates backwards;
// tf == t0 returns at once with 0 steps). Step-size control uses the real parts of the first n_err
// components. obs(double t_j, double h_j, const S* x_j, const S* x_j_plus_1) is called after each
// accepted step, x_j being the state at the start of the step; the pointers are valid during the
// call only; it may return false to stop the integration there. Throws Error(invalid_input) on
// invalid arguments (check_integration); numerical outcomes are reported in the returned stats
// (driver.hpp).
template <class S, class Rhs, class Observer>
IntegrationStats integrate_adaptive(Rhs& f, int n, int n_err, double t0, double tf, S* x, const IntegratorOptions& opt,
                                    IntegratorWorkspace<S>& ws, Observer&& obs) {
  check_integration(n, n_err, t0, tf, opt);
  ws.resize(n);
  return with_tableau(
      opt.method, [&](auto tab) { return erk::integrate<decltype(tab)>(f, n, n_err, t0, tf, x, opt, ws.data(), obs); });
}

template <class S, class Rhs>
IntegrationStats integrate_adaptive(Rhs& f, int n, int n_err, double t0, double tf, S* x, const IntegratorOptions& opt,
                                    IntegratorWorkspace<S>& ws) {
  erk::NoObserver none;
  return integrate_adaptive(f, n, n_err, t0, tf, x, opt, ws, none);
}

// Replays a recorded mesh: step j goes from t[j] with signed size h[j], j = 0..m-1, with no step
// control (used by finite differences on a frozen mesh, and to recompute a trajectory bit for bit:
// `compensated` and `method` must then be the IntegratorOptions::compensated and ::method of the
// recorded run).
// Stops with non_finite (t_end = t[j], x = the state at t[j]) if a derivative is not finite;
// otherwise t_end = t[m-1] + h[m-1].
template <class S, class Rhs>
IntegrationStats integrate_on_mesh(Rhs& f, int n, const double* t, const double* h, long m, S* x,
                                   IntegratorWorkspace<S>& ws, bool compensated = true, Method method = Method::rk87) {
  if (n < 1)
    throw Error(ErrorKind::invalid_input, "sens::integrate_on_mesh: n must be >= 1, but a value of " +
                                              std::to_string(n) + " was detected instead");
  if (m < 0)
    throw Error(ErrorKind::invalid_input, "sens::integrate_on_mesh: m must be >= 0, but a value of " +
                                              std::to_string(m) + " was detected instead");
  ws.resize(n);
  return with_tableau(method, [&](auto tab) {
    return erk::integrate_on_mesh<decltype(tab)>(f, n, t, h, m, x, ws.data(), compensated);
  });
}

// The same with an observer of the replayed steps (it may return false to stop: cancelled).
template <class S, class Rhs, class Observer>
IntegrationStats integrate_on_mesh(Rhs& f, int n, const double* t, const double* h, long m, S* x,
                                   IntegratorWorkspace<S>& ws, Observer&& obs, bool compensated = true,
                                   Method method = Method::rk87) {
  if (n < 1 || m < 0)
    throw Error(ErrorKind::invalid_input, "sens::integrate_on_mesh: n must be >= 1 and m >= 0, but n = " +
                                              std::to_string(n) + " and m = " + std::to_string(m) + " were given");
  ws.resize(n);
  return with_tableau(method, [&](auto tab) {
    return erk::integrate_on_mesh<decltype(tab)>(f, n, t, h, m, x, ws.data(), obs, compensated);
  });
}

SENS_END_NAMESPACE
