// sens: the adaptive driver of the embedded Runge-Kutta integrator (namespace sens::erk): the loop
// of attempts over stepper.hpp's steps and controller.hpp's decisions, and its outcomes. Host and
// device (NVRTC) alike; the host's checked entry points are in integrate.hpp.
//
// A step is accepted iff its error norm err <= 1 (stepper.hpp); the next size is the controller's
// (controller.hpp), capped by max_step when that is set. The final step is shortened (or
// stretched by at most 1%, which avoids a tiny last step) so that it lands exactly on tf.
//
// Outcomes (IntegrationStatus):
//   success              reached tf; x holds x(tf).
//   non_finite           the derivative at the start of a step (an accepted point, or t0) has a
//                        non-finite value, or an accepted step produced a non-finite derivative
//                        part (an STM or STT entry): t_end is the start of that step. Also reported
//                        when the step size underflows while the last rejection was caused by
//                        non-finite stage values: the rhs cannot be evaluated beyond t_end.
//   step_size_underflow  the controller asked for |h| < max(min_step, 16 eps |t|), or for a step
//                        that does not advance t in floating point; t_end = t.
//   too_many_steps       accepted + rejected steps would exceed max_steps; t_end = t.
//   cancelled            the observer returned false after an accepted step; t_end = the end of
//                        that step.
// On every outcome x holds the last accepted state, i.e. the state at t_end. A rejected step leaves
// the compensation buffer untouched; integrate_on_mesh replays it from 0 like integrate does.
//
// Finiteness is checked once per step, on the new state, not after every stage: a non-finite
// stage propagates into the new state (every stage of RK8(7)13M feeds its solution; the last
// stage of Verner 9(8) feeds only the error estimate, whose NaN rejects the step).
#pragma once

#include <sens/config.hpp>
#include <sens/integrator/controller.hpp>
#include <sens/integrator/options.hpp>
#include <sens/integrator/stepper.hpp>

SENS_BEGIN_NAMESPACE
namespace erk {

namespace detail {
// Calls an observer of accepted steps; true unless it returned false (an observer may return
// void or bool).
template <class O, class S>
SENS_HD inline auto observe(O& obs, double t, double h, const S* x, const S* x_new, int)
    -> decltype(bool(obs(t, h, x, x_new))) {
  return obs(t, h, x, x_new);
}
template <class O, class S>
SENS_HD inline bool observe(O& obs, double t, double h, const S* x, const S* x_new, long) {
  obs(t, h, x, x_new);
  return true;
}
}  // namespace detail

// An observer that ignores every step.
struct NoObserver {
  template <class S>
  SENS_HD void operator()(double, double, const S*, const S*) const {}
};

// One adaptive integration between two attempts: what integrate() below keeps from one step to the
// next, exposed so that a caller can advance many integrations one attempt at a time (the GPU
// batch kernel, backends/cuda/kernels/batch_kernel.hpp: each thread interleaves the trajectories it
// takes without leaving the step loop). begin() starts one, attempt() makes one attempt (an
// accepted or rejected step, or the detection of an end), finish() hands back the state.
// integrate() is exactly begin + attempt until it returns false + finish, so every caller does
// the same operations in the same order. begin and attempt take the tableau T; one integration
// must use the same T throughout (the workspace layout depends on it).
template <class S>
struct Integration {
  IntegrationStats st;  // the outcome so far; complete (t_end included) once running is false
  double t = 0.0;       // the time reached (the start of the next attempt)
  double tf = 0.0;
  double dir = 1.0;  // sign of tf - t0
  double h = 0.0;    // the magnitude the controller wants for the next attempt
  bool after_reject = false, reject_non_finite = false;
  bool running = false;
  S* k = nullptr;   // the T::stages stage derivatives; stage 0 holds f(t, xc) between attempts
  S* y = nullptr;   // the stage state
  S* xc = nullptr;  // the state at t
  S* xn = nullptr;  // the candidate state of the attempt
  S* ec = nullptr;  // the compensation of xc (compensated_update)
  S* en = nullptr;  // that of xn
};

namespace detail {
template <class S>
SENS_HD inline bool stop(Integration<S>& it) {
  it.st.t_end = it.t;
  it.running = false;
  return false;
}
}  // namespace detail

// Starts the integration of x0 (n components) from t0 to tf in `work` (workspace_size<T>(n) scalars):
// copies x0 into it, evaluates f(t0, x0) and picks the first step size. Returns it.running: false
// when there is nothing to do (tf == t0) or f(t0, x0) is not finite (status non_finite). x0 may
// be the last n scalars of `work` (the candidate's compensation, not written before the first
// attempt).
template <class T = Rk87Tableau, class S, class Rhs, class A = SerialAlgebra>
SENS_HD inline bool begin(Rhs& f, int n, int n_err, double t0, double tf, const S* x0, const IntegratorOptions& opt,
                          S* work, Integration<S>& it, const A& alg = A{}) {
  it.st = IntegrationStats{};
  it.st.t_end = t0;
  it.t = t0;
  it.tf = tf;
  it.after_reject = false;
  it.reject_non_finite = false;
  it.running = false;
  it.k = work;
  it.y = work + T::stages * n;
  it.xc = work + (T::stages + 1) * n;
  it.xn = work + (T::stages + 2) * n;
  it.ec = work + (T::stages + 3) * n;
  it.en = work + (T::stages + 4) * n;
  alg.assign(n, x0, it.xc);
  alg.zero(n, it.ec);
  if (tf == t0) return false;

  it.dir = tf > t0 ? 1.0 : -1.0;
  const double span = detail::magnitude(tf - t0);
  const double cap = opt.max_step > 0.0 ? detail::min_of(opt.max_step, span) : span;
  f(t0, static_cast<const S*>(it.xc), it.k);
  ++it.st.rhs_evaluations;
  if (!detail::values_finite(n, it.k)) {
    it.st.status = IntegrationStatus::non_finite;
    return false;
  }
  it.h = opt.initial_step > 0.0 ? detail::min_of(opt.initial_step, cap)
                                : starting_step<T>(f, n, n_err, t0, it.dir, cap, static_cast<const S*>(it.xc), opt,
                                                   it.k, it.y, it.st.rhs_evaluations, alg);
  it.running = true;
  return true;
}

// One attempt of a running integration: a step of the size the controller wants, accepted (the
// observer hears of it and the state moves on) or rejected (the size shrinks), or the end (tf
// reached, underflow, too many steps, a non-finite value, the observer's stop). Returns
// it.running. The outcomes are those of the top of this file.
template <class T = Rk87Tableau, class S, class Rhs, class Observer, class A = SerialAlgebra>
SENS_HD inline bool attempt(Rhs& f, int n, int n_err, const IntegratorOptions& opt, Integration<S>& it, Observer& obs,
                            const A& alg = A{}) {
  constexpr double eps = 2.220446049250313080847e-16;  // DBL_EPSILON
  IntegrationStats& st = it.st;
  const double t = it.t, h = it.h, dir = it.dir;
  // h is the magnitude the controller wants for this attempt. A NaN or zero h, or one that does
  // not move t, is an underflow.
  const double floor = detail::max_of(opt.min_step, 16.0 * eps * detail::magnitude(t));
  if (!(h >= floor) || !(h > 0.0) || t + dir * h == t) {
    st.status = it.reject_non_finite ? IntegrationStatus::non_finite : IntegrationStatus::step_size_underflow;
    return detail::stop(it);
  }
  if (st.steps + st.rejected_steps >= opt.max_steps) {
    st.status = IntegrationStatus::too_many_steps;
    return detail::stop(it);
  }
  const double remaining = it.tf - t;
  const bool last = 1.01 * h >= detail::magnitude(remaining);
  const double hs = last ? remaining : dir * h;

  stages_update<T>(f, n, t, hs, opt.compensated, static_cast<const S*>(it.xc), static_cast<const S*>(it.ec), it.xn,
                   it.en, it.k, it.y, alg);
  st.rhs_evaluations += T::stages - 1;
  const double err = alg.template error_norm<T>(n, n_err, hs, static_cast<const S*>(it.xc),
                                                static_cast<const S*>(it.xn), static_cast<const S*>(it.k), opt);
  const double h_used = detail::magnitude(hs);
  if (err <= 1.0 && detail::values_finite(n, it.xn)) {  // accepted (false for NaN)
    if (!alg.parts_finite(n, it.xn)) {                  // finite values, non-finite derivative parts
      st.status = IntegrationStatus::non_finite;
      return detail::stop(it);
    }
    const bool go_on = detail::observe(obs, t, hs, static_cast<const S*>(it.xc), static_cast<const S*>(it.xn), 0);
    S* tmp = it.xc;
    it.xc = it.xn;
    it.xn = tmp;
    tmp = it.ec;
    it.ec = it.en;
    it.en = tmp;
    it.t = last ? it.tf : t + hs;
    ++st.steps;
    st.last_step = hs;
    if (!go_on) {
      st.status = IntegrationStatus::cancelled;
      return detail::stop(it);
    }
    if (last) return detail::stop(it);
    f(it.t, static_cast<const S*>(it.xc), it.k);
    ++st.rhs_evaluations;
    if (!detail::values_finite(n, it.k)) {
      st.status = IntegrationStatus::non_finite;
      return detail::stop(it);
    }
    it.h = h_used * accepted_factor<T>(err, it.after_reject, opt);
    it.after_reject = false;
    it.reject_non_finite = false;
  } else {  // rejected; stage 0 of k = f(t, x) is still valid
    ++st.rejected_steps;
    it.reject_non_finite = !::sens::detail::is_finite(err) || !detail::values_finite(n, it.xn);
    it.h = h_used * rejected_factor<T>(err, it.reject_non_finite, opt);
    it.after_reject = true;
  }
  if (opt.max_step > 0.0) it.h = detail::min_of(it.h, opt.max_step);
  return true;
}

// The state at it.st.t_end (n components) into x, and the outcome.
template <class S>
SENS_HD inline IntegrationStats finish(int n, const Integration<S>& it, S* x) {
  for (int i = 0; i < n; ++i) x[i] = it.xc[i];
  return it.st;
}

// Adaptive integration of x (n components, in/out) from t0 to tf (tf < t0 integrates backwards;
// tf == t0 returns at once with 0 steps). Step-size control uses the real parts of the first n_err
// components. work holds workspace_size<T>(n) scalars. obs(t_j, h_j, x_j, x_j_plus_1) is called after
// each accepted step, x_j being the state at the start of the step; the pointers are valid during
// the call only; it returns void, or bool where false stops the integration (status cancelled,
// t_end = t_j + h_j). The arguments are not checked here (the host driver integrate_adaptive
// does); numerical outcomes are reported in the returned stats.
template <class T = Rk87Tableau, class S, class Rhs, class Observer>
SENS_HD IntegrationStats integrate(Rhs& f, int n, int n_err, double t0, double tf, S* x, const IntegratorOptions& opt,
                                   S* work, Observer& obs) {
  Integration<S> it;
  if (begin<T>(f, n, n_err, t0, tf, static_cast<const S*>(x), opt, work, it))
    while (attempt<T>(f, n, n_err, opt, it, obs)) {
    }
  return finish(n, it, x);
}

// Replays a recorded mesh: step j goes from t[j] with signed size h[j], j = 0..m-1, with no step
// control (finite differences on a frozen mesh; recomputing a trajectory bit for bit). Stops with
// non_finite (t_end = t[j], x = the state at t[j]) if a derivative or a new state is not finite;
// otherwise t_end = t[m-1] + h[m-1]. work holds workspace_size<T>(n) scalars.
// obs(t_j, h_j, x_j, x_j_plus_1) is called after each step, as for integrate().
template <class T = Rk87Tableau, class S, class Rhs, class Observer>
SENS_HD IntegrationStats integrate_on_mesh(Rhs& f, int n, const double* t, const double* h, long m, S* x, S* work,
                                           Observer& obs, bool compensated = true) {
  IntegrationStats st;
  st.t_end = m > 0 ? t[0] : 0.0;
  S* k = work;
  S* y = work + T::stages * n;
  S* xc = work + (T::stages + 1) * n;
  S* xn = work + (T::stages + 2) * n;
  S* ec = work + (T::stages + 3) * n;
  S* en = work + (T::stages + 4) * n;
  for (int i = 0; i < n; ++i) {
    xc[i] = x[i];
    ec[i] = S(0.0);
  }
  for (long j = 0; j < m; ++j) {
    st.t_end = t[j];
    f(t[j], static_cast<const S*>(xc), k);
    ++st.rhs_evaluations;
    if (!detail::values_finite(n, k)) {
      st.status = IntegrationStatus::non_finite;
      break;
    }
    stages_update<T>(f, n, t[j], h[j], compensated, static_cast<const S*>(xc), static_cast<const S*>(ec), xn, en, k, y);
    st.rhs_evaluations += T::stages - 1;
    if (!detail::parts_finite(n, xn)) {
      st.status = IntegrationStatus::non_finite;
      break;
    }
    const bool go_on = detail::observe(obs, t[j], h[j], static_cast<const S*>(xc), static_cast<const S*>(xn), 0);
    S* tmp = xc;
    xc = xn;
    xn = tmp;
    tmp = ec;
    ec = en;
    en = tmp;
    ++st.steps;
    st.last_step = h[j];
    st.t_end = t[j] + h[j];
    if (!go_on) {
      st.status = IntegrationStatus::cancelled;
      break;
    }
  }
  for (int i = 0; i < n; ++i) x[i] = xc[i];
  return st;
}

template <class T = Rk87Tableau, class S, class Rhs>
SENS_HD IntegrationStats integrate_on_mesh(Rhs& f, int n, const double* t, const double* h, long m, S* x, S* work,
                                           bool compensated = true) {
  NoObserver none;
  return integrate_on_mesh<T>(f, n, t, h, m, x, work, none, compensated);
}

}  // namespace erk
SENS_END_NAMESPACE
