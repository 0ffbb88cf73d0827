// sens: step-size control of the adaptive embedded Runge-Kutta integrator (namespace sens::erk):
// the first step size, and the factor by which an accepted or a rejected step changes the next
// one. Host and device (NVRTC) alike, like stepper.hpp; every decision is a plain double computed
// from real parts, so a dual / hyper-dual / complex / augmented run (state + STM + STT, the state
// as the first n_err components) takes exactly the steps of the state-only double run, as long as
// the rhs gives the same real parts.
//
// With err the error norm of a step (stepper.hpp) and q = T::embedded_order, est = O(h^(q+1)), so
// the next step size is
//
//     h_new = h * clamp(safety * err^(-1/(q+1)), fac_min, fac_max)
//
// (err = 0 gives fac_max), except that the step right after a rejection may not grow (h_new <= h),
// and a rejected step is retried with h * max(fac_min, safety * err^(-1/(q+1))). A step whose
// error norm is not finite (a stage produced Inf/NaN in a value) is retried with fac_min. The
// roots are kth_root's, from + - * / alone, so that the host and the GPU take the same steps.
#pragma once

#include <sens/config.hpp>
#include <sens/integrator/options.hpp>
#include <sens/integrator/stepper.hpp>

SENS_BEGIN_NAMESPACE
namespace erk {

// x^(1/K) for finite x > 0 and an integer K >= 2, from + - * / alone: the same bits on every
// IEEE double machine without FMA contraction, host and device alike (the libm pow and cbrt of
// glibc and of CUDA round differently, which made the GPU batch take other steps than the CPU).
// Accurate to a few ulps, which is all that step-size control needs. x is scaled by exact powers
// of 2^K into [1, 2^K); Newton's iteration y <- ((K - 1) y + m / y^(K-1)) / K then starts from the
// chord 1 + (m - 1) / (2^K - 1), which lies below the root, so the first step lands above it and
// the iterates decrease monotonically until they stop moving.
template <int K>
SENS_HD inline double kth_root(double x) {
  static_assert(K >= 2 && K <= 16, "kth_root: K in [2, 16]");
  constexpr double big = static_cast<double>(1ULL << K);  // 2^K
  double big16 = 1.0;                                     // 2^(16 K)
  for (int i = 0; i < 16; ++i) big16 *= big;
  double m = x, scale = 1.0;  // x = m * scale^K
  while (m >= big16) {
    m /= big16;
    scale *= 65536.0;
  }
  while (m < 1.0 / big16) {
    m *= big16;
    scale /= 65536.0;
  }
  while (m >= big) {
    m /= big;
    scale *= 2.0;
  }
  while (m < 1.0) {
    m *= big;
    scale /= 2.0;
  }
  double y = 1.0 + (m - 1.0) / (big - 1.0);
  for (int it = 0; it < 64; ++it) {
    double p = y;  // y^(K-1)
    for (int i = 2; i < K; ++i) p *= y;
    const double next = (static_cast<double>(K - 1) * y + m / p) / static_cast<double>(K);
    if (it > 0 && !(next < y)) break;  // from the first iterate on the sequence decreases
    y = next;
  }
  return y * scale;
}

// err^(-1/(q+1)) for the embedded order q of tableau T: three square roots for q = 7 (RK8(7)13M),
// kth_root otherwise (Verner 9(8): the ninth root).
template <class T>
SENS_HD inline double inverse_error_root(double err) {
  if constexpr (T::embedded_order == 7) {
    return 1.0 / sqrt(sqrt(sqrt(err)));
  } else {
    return 1.0 / kth_root<T::embedded_order + 1>(err);
  }
}

// The factor h_new / h after an accepted step of error norm err (the top of this file).
template <class T>
SENS_HD inline double accepted_factor(double err, bool after_reject, const IntegratorOptions& opt) {
  double fac =
      err == 0.0 ? opt.fac_max : detail::clamp_to(opt.safety * inverse_error_root<T>(err), opt.fac_min, opt.fac_max);
  if (after_reject) fac = detail::min_of(fac, 1.0);
  return fac;
}

// The factor h_retry / h after a rejected step of error norm err; non_finite: the step produced a
// non-finite value (err is then meaningless).
template <class T>
SENS_HD inline double rejected_factor(double err, bool non_finite, const IntegratorOptions& opt) {
  return non_finite ? opt.fac_min : detail::max_of(opt.fac_min, opt.safety * inverse_error_root<T>(err));
}

// Hairer's starting step (Hairer, Norsett, Wanner, "Solving ODEs I", 2nd ed., Sec. II.4), with the
// RMS norm weighted by sc_i = atol + rtol |x0_i| over the controlled components and p = T::order:
//   d0 = |x0|, d1 = |f0|; h0 = 0.01 d0 / d1 (1e-6 if d0 or d1 < 1e-5);
//   d2 = |f(t0 + h0, x0 + h0 f0) - f0| / h0;
//   h1 = (0.01 / max(d1, d2))^(1/(p+1))  (max(1e-6, 1e-3 h0) if max(d1, d2) <= 1e-15);
//   h  = min(100 h0, h1).
// Returns |h|; f0 = k (stage 0) must hold f(t0, x0). Uses y and stage 1 of k as scratch.
template <class T = Rk87Tableau, class S, class Rhs, class A = SerialAlgebra>
SENS_HD inline double starting_step(Rhs& f, int n, int n_err, double t0, double dir, double h_cap, const S* x0,
                                    const IntegratorOptions& opt, S* k, S* y, long& evals, const A& alg = A{}) {
  const S* f0 = k;
  double d0 = 0.0, d1 = 0.0;
  for (int i = 0; i < n_err; ++i) {
    const double sc = opt.atol + opt.rtol * detail::magnitude(value(x0[i]));
    if (sc == 0.0) continue;  // atol = 0 and x0_i = 0: no scale for this component
    const double u = value(x0[i]) / sc, v = value(f0[i]) / sc;
    d0 += u * u;
    d1 += v * v;
  }
  d0 = sqrt(d0 / n_err);
  d1 = sqrt(d1 / n_err);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = detail::min_of(h0, h_cap);

  alg.axpy(n, x0, dir * h0, f0, y);
  S* f1 = k + n;
  f(t0 + dir * h0, static_cast<const S*>(y), f1);
  ++evals;
  double d2 = 0.0;
  for (int i = 0; i < n_err; ++i) {
    const double sc = opt.atol + opt.rtol * detail::magnitude(value(x0[i]));
    if (sc == 0.0) continue;
    const double w = (value(f1[i]) - value(f0[i])) / sc;
    d2 += w * w;
  }
  d2 = sqrt(d2 / n_err) / h0;
  if (!::sens::detail::is_finite(d2)) return h0;  // the probe left the domain of f: start small
  const double dmax = detail::max_of(d1, d2);
  const double h1 = dmax <= 1e-15 ? detail::max_of(1e-6, 1e-3 * h0) : kth_root<T::order + 1>(0.01 / dmax);
  return detail::min_of(detail::min_of(100.0 * h0, h1), h_cap);
}

}  // namespace erk
SENS_END_NAMESPACE
