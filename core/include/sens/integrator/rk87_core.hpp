// sens: the adaptive explicit embedded Runge-Kutta integrator, templated on the tableau T and the
// scalar type S: the ONE source of its arithmetic, compiled by g++ for the host driver (rk87.hpp,
// every CPU backend) and by NVRTC for the device kernels (backends/cuda). No standard header, no
// heap, every function SENS_HD; the caller owns the storage.
//
// T is a tableau type (stages, order p, embedded_order q, c, a, b, bhat, e and the nonzero
// patterns a_nnz/a_cols, b_nnz/b_cols, e_nnz/e_cols): Rk87Tableau, the Prince-Dormand
// RK8(7)13M pair (rk87_tableau.hpp, the GPU paper's "ODE 78", the default: sens::Method::rk87), or
// Verner98Tableau, Verner's 9(8) pair (verner98_tableau.hpp, sens::Method::verner98). Every
// function takes T as its first template parameter, defaulting to Rk87Tableau.
//
// S is double, std::complex<double>, sens::Dual<N>, sens::HyperDual<N> or sens::HyperPair: the
// same stepper propagates a plain state, a complex-step state, or a state carrying derivative
// parts. The right-hand side is any callable f(double t, const S* x, S* dxdt) (a template
// parameter, so the call is inlined).
//
// Step-size control (error per step, local extrapolation: the order-p solution is propagated).
// With est_i = h * sum_s (b_s - bhat_s) k_s,i the embedded error estimate, the error norm of a step
// is the max norm over the n_err controlled components, from real parts only:
//
//     err = max_{i < n_err} |value(est_i)| / (atol + rtol * max(|value(x_i)|, |value(x_new_i)|))
//
// The step is accepted iff err <= 1. Since est = O(h^(q+1)), the next step size is
//
//     h_new = h * clamp(safety * err^(-1/(q+1)), fac_min, fac_max)
//
// (err = 0 gives fac_max), except that the step right after a rejection may not grow
// (h_new <= h), and a rejected step is retried with h * max(fac_min, safety * err^(-1/(q+1))).
// (err^(-1/8) for RK8(7)13M, err^(-1/9) for Verner 9(8); detail::inverse_error_root.)
// A step whose error norm is not finite (a stage produced Inf/NaN in a value) is rejected with
// fac_min. h_new is further capped by max_step when that is set. The final step is shortened (or
// stretched by at most 1%, which avoids a tiny last step) so that it lands exactly on tf.
//
// Every control decision is a plain double computed from real parts, and the step-size floor
// below uses only t: a dual / hyper-dual / complex / augmented run (state + STM + STT, with the
// state as the first n_err components) therefore takes exactly the same steps as the state-only
// double run, as long as the rhs gives the same real parts.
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
// On every outcome x holds the last accepted state, i.e. the state at t_end.
//
// The update x_new = x + h sum_s b_s k_s is compensated by default (IntegratorOptions::compensated;
// Kahan summation, detail::compensated_update): the driver carries the rounding error of the
// last update in a second buffer and adds it to the next increment, in every part of S. A
// rejected step leaves it untouched; integrate_on_mesh replays it from 0 like integrate does.
//
// Finiteness is checked once per step, on the new state, not after every stage: a non-finite
// stage propagates into the new state (every stage of RK8(7)13M feeds its solution; the last
// stage of Verner 9(8) feeds only the error estimate, whose NaN rejects the step).
//
// Performance: the stage combinations are unrolled at compile time over the nonzero tableau
// entries only, one tight loop over the components per stage (restrict-qualified, so it
// vectorises for S = double). For the sens scalar families (complex, Dual, HyperDual, HyperPair:
// plain arrays of doubles on which s * x and x + y act part by part, FlatParts in
// scalar_traits.hpp) the same loop runs over the flat array of doubles, which gives the same bits
// as the operator path and is about 3x faster for Dual<6>. The error combination runs over the
// n_err controlled components on their real parts only.
//
// Bit-for-bit agreement between scalar types and between host and device relies on IEEE
// semantics without FMA contraction (-ffp-contract=off on the host, --fmad=false under NVRTC)
// and without fast-math (the non-finite checks rely on that too).
#pragma once

#include <sens/config.hpp>
#include <sens/integrator/options.hpp>
#include <sens/integrator/rk87_tableau.hpp>
#include <sens/integrator/verner98_tableau.hpp>
#include <sens/scalar/scalar_traits.hpp>

SENS_BEGIN_NAMESPACE
namespace rk87 {

// Scalars of storage one integration with tableau T needs for n components: the T::stages stage
// derivatives (stage s at k + s * n), the stage state, two state buffers and two compensation
// buffers (see compensated_update) the driver swaps between steps. 18 n for RK8(7)13M.
template <class T = Rk87Tableau>
SENS_HD constexpr long workspace_size(int n) {
  return (T::stages + 5L) * n;
}
// The largest of them over the methods of sens::Method (a workspace that serves every method).
SENS_HD constexpr long max_workspace_size(int n) {
  return workspace_size<Rk87Tableau>(n) < workspace_size<Verner98Tableau>(n) ? workspace_size<Verner98Tableau>(n)
                                                                             : workspace_size<Rk87Tableau>(n);
}

namespace detail {

template <int... Q>
struct IntSeq {};
template <int N, int... Q>
struct MakeIntSeq : MakeIntSeq<N - 1, N - 1, Q...> {};
template <int... Q>
struct MakeIntSeq<0, Q...> {
  using type = IntSeq<Q...>;
};
template <int N>
using make_int_seq = typename MakeIntSeq<N>::type;

// Row r of the combination table of tableau T: r = 1..T::stages-1 is row r of a (the input of
// stage r), r = T::stages is b. These read the tableau only in constant expressions, which is what
// device code allows for a host constexpr array (CUDA C++ Programming Guide, "constexpr
// variables").
template <class T, int R>
SENS_HD constexpr int row_nnz() {
  return R == T::stages ? T::b_nnz : T::a_nnz[R];
}
template <class T, int R, int Q>
SENS_HD constexpr int row_col() {
  return R == T::stages ? T::b_cols[Q] : T::a_cols[R][Q];
}
template <class T, int R, int Q>
SENS_HD constexpr double row_weight() {
  return R == T::stages ? T::b[row_col<T, R, Q>()] : T::a[R][row_col<T, R, Q>()];
}
template <class T, int Q>
SENS_HD constexpr double error_weight() {
  return T::e[T::e_cols[Q]];
}

// sum_q w_q k_{col_q, i} over the nonzero entries of row R, as a left fold in column order:
// ((w_0 k_0 + w_1 k_1) + w_2 k_2) + ...
template <class T, int R, class V, int... Q>
SENS_HD_INLINE V row_sum(IntSeq<Q...>, const V* __restrict__ k, int stride, int i) {
  return (... + (row_weight<T, R, Q>() * k[row_col<T, R, Q>() * stride + i]));
}
template <class T, int R, class V>
SENS_HD_INLINE V row_sum(const V* __restrict__ k, int stride, int i) {
  return row_sum<T, R>(make_int_seq<row_nnz<T, R>()>{}, k, stride, i);
}

// The loops over the flat double arrays of the scalar families (combine, increment and
// compensated_update below), one copy per instruction set (SENS_HOST_CLONES, config.hpp): the
// dual and hyper-dual stage combinations, most of the integrator's own time in an STM or STT run,
// at the machine's vector width. (The plain double state keeps the direct loop: n components,
// too few for a dispatched call to pay.)
template <class T, int R>
SENS_HOST_CLONES SENS_HD inline void combine_flat(int m, double h, const double* __restrict__ xf,
                                                  const double* __restrict__ kf, double* __restrict__ yf) {
  for (int i = 0; i < m; ++i) yf[i] = xf[i] + h * row_sum<T, R>(kf, m, i);
}
template <class T>
SENS_HOST_CLONES SENS_HD inline void increment_flat(int m, double h, const double* __restrict__ kf,
                                                    double* __restrict__ df) {
  for (int i = 0; i < m; ++i) df[i] = h * row_sum<T, T::stages>(kf, m, i);
}
template <class T>
SENS_HOST_CLONES SENS_HD inline void compensated_update_flat(int m, double h, const double* __restrict__ xf,
                                                             const double* __restrict__ ef,
                                                             const double* __restrict__ kf, double* __restrict__ yf,
                                                             double* __restrict__ enf) {
  for (int i = 0; i < m; ++i) {
    const double d = h * row_sum<T, T::stages>(kf, m, i) + ef[i];
    yf[i] = xf[i] + d;
    enf[i] = (xf[i] - yf[i]) + d;
  }
}

// y_i = x_i + h * row_sum_i over n components; on the flat double array when S is a sens scalar
// family (the same bits, one tight loop).
template <class T, int R, class S>
SENS_HD inline void combine(int n, double h, const S* __restrict__ x, const S* __restrict__ k, S* __restrict__ y) {
  constexpr int parts = FlatParts<S>::value;
  if constexpr (parts > 0) {
    combine_flat<T, R>(n * parts, h, reinterpret_cast<const double*>(x), reinterpret_cast<const double*>(k),
                       reinterpret_cast<double*>(y));
  } else {
    for (int i = 0; i < n; ++i) y[i] = x[i] + h * row_sum<T, R>(k, n, i);
  }
}

// dx_i = h * row_sum_i of b: the increment of the propagated solution.
template <class T, class S>
SENS_HD inline void increment(int n, double h, const S* __restrict__ k, S* __restrict__ dx) {
  constexpr int parts = FlatParts<S>::value;
  if constexpr (parts > 0) {
    increment_flat<T>(n * parts, h, reinterpret_cast<const double*>(k), reinterpret_cast<double*>(dx));
  } else {
    for (int i = 0; i < n; ++i) dx[i] = h * row_sum<T, T::stages>(k, n, i);
  }
}

// Compensated update of the propagated solution (Kahan's summation applied to the step, as in
// Hairer, McLachlan and Razakarivony, "Achieving Brouwer's law with implicit Runge-Kutta
// methods", BIT 48 (2008), Sec. 3): with e_i the rounding error the previous updates left
// behind,
//
//     d_i = h * row_sum_i(b) + e_i,   x_new_i = x_i + d_i,   e_new_i = (x_i - x_new_i) + d_i,
//
// so that x_new + e_new = x + h sum b k to within a rounding of the small increment, and the
// rounding of x + small, eps |x| per step, no longer accumulates over the steps (it is carried
// in e and added to the next increment). (x_i - x_new_i) is exact (Sterbenz) whenever the
// increment is smaller than x, the case the compensation is for.
// For the sens scalar families the same three operations run part by part on the flat array of
// doubles: the value parts get exactly the double run's bits, and each derivative part (an STM or
// STT entry, carried as a part of a dual / hyper-dual number or as a component of the augmented
// state) is compensated alike, with the same operations in the same order, so dual, hyperdual
// and variational stay bit-identical.
template <class T, class S>
SENS_HD inline void compensated_update(int n, double h, const S* __restrict__ x, const S* __restrict__ e,
                                       const S* __restrict__ k, S* __restrict__ x_new, S* __restrict__ e_new) {
  constexpr int parts = FlatParts<S>::value;
  if constexpr (parts > 0) {
    compensated_update_flat<T>(n * parts, h, reinterpret_cast<const double*>(x), reinterpret_cast<const double*>(e),
                               reinterpret_cast<const double*>(k), reinterpret_cast<double*>(x_new),
                               reinterpret_cast<double*>(e_new));
  } else {
    for (int i = 0; i < n; ++i) {
      const S d = h * row_sum<T, T::stages>(k, n, i) + e[i];
      x_new[i] = x[i] + d;
      e_new[i] = (x[i] - x_new[i]) + d;
    }
  }
}

// Stages R..T::stages-1: input from row R of a, then k_R = f(t + c_R h, y).
template <class T, int R, class S, class Rhs>
SENS_HD inline void stages_from(Rhs& f, int n, double t, double h, const S* x, S* k, S* y) {
  if constexpr (R < T::stages) {
    combine<T, R>(n, h, x, k, y);
    f(t + T::c[R] * h, static_cast<const S*>(y), k + R * n);
    stages_from<T, R + 1>(f, n, t, h, x, k, y);
  }
}

template <class T>
SENS_HD inline T max_of(T a, T b) {
  return a < b ? b : a;
}
template <class T>
SENS_HD inline T min_of(T a, T b) {
  return b < a ? b : a;
}
SENS_HD inline double clamp_to(double v, double lo, double hi) { return v < lo ? lo : (hi < v ? hi : v); }
SENS_HD inline double magnitude(double v) { return v < 0.0 ? -v : v; }

// True iff the real parts of v[0..n) are all finite.
template <class S>
SENS_HD inline bool values_finite(int n, const S* v) {
  bool ok = true;
  for (int i = 0; i < n; ++i) ok = ok && ::sens::detail::is_finite(value(v[i]));
  return ok;
}
// True iff every part (value and derivatives) of v[0..n) is finite.
template <class S>
SENS_HD inline bool parts_finite(int n, const S* v) {
  constexpr int parts = FlatParts<S>::value;
  if constexpr (parts > 0) {
    const double* f = reinterpret_cast<const double*>(v);
    bool ok = true;
    for (int i = 0; i < n * parts; ++i) ok = ok && ::sens::detail::is_finite(f[i]);
    return ok;
  } else {
    return values_finite(n, v);
  }
}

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
  double big16 = 1.0;                                      // 2^(16 K)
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

// The controller's err^(-1/(q+1)) for the embedded order q of tableau T: three square roots for
// q = 7 (RK8(7)13M), kth_root otherwise (Verner 9(8): the ninth root).
template <class T>
SENS_HD inline double inverse_error_root(double err) {
  if constexpr (T::embedded_order == 7) {
    return 1.0 / sqrt(sqrt(sqrt(err)));
  } else {
    return 1.0 / kth_root<T::embedded_order + 1>(err);
  }
}

// The scaled max-norm of the embedded error estimate (see the top of this file), over the first
// n_err components and from real parts only. NaN if any part of it is NaN.
template <class T, class S, int... Q>
SENS_HD inline double error_norm(IntSeq<Q...>, int n, int n_err, double h, const S* x, const S* x_new, const S* k,
                                 const IntegratorOptions& opt) {
  double norm = 0.0;
  for (int i = 0; i < n_err; ++i) {
    const double est = h * (... + (error_weight<T, Q>() * value(k[T::e_cols[Q] * n + i])));
    const double scale = opt.atol + opt.rtol * max_of(magnitude(value(x[i])), magnitude(value(x_new[i])));
    const double ratio = est == 0.0 ? 0.0 : magnitude(est) / scale;
    if (!(ratio <= norm)) norm = ratio;  // also picks up a NaN, which then sticks
  }
  return norm;
}

}  // namespace detail

// Every function below takes the tableau as its first template parameter T (Rk87Tableau by
// default, the seed's method; Verner98Tableau for Verner's 9(8)): one implementation serves both.

// Stages 1..T::stages-1 and the propagated solution x_new = x + h sum_s b_s k_s, given k = f(t, x)
// in stage 0. k holds T::stages * n scalars, y n scalars (the stage state).
template <class T = Rk87Tableau, class S, class Rhs>
SENS_HD inline void stages(Rhs& f, int n, double t, double h, const S* x, S* x_new, S* k, S* y) {
  detail::stages_from<T, 1>(f, n, t, h, x, k, y);
  detail::combine<T, T::stages>(n, h, x, k, x_new);
}

// The same stages, then the compensated propagated solution (detail::compensated_update): x_new =
// x + (h sum_s b_s k_s + e), e_new its rounding error. e, e_new: n scalars each (e = 0 at the
// start of an integration).
template <class T = Rk87Tableau, class S, class Rhs>
SENS_HD inline void stages_compensated(Rhs& f, int n, double t, double h, const S* x, const S* e, S* x_new, S* e_new,
                                       S* k, S* y) {
  detail::stages_from<T, 1>(f, n, t, h, x, k, y);
  detail::compensated_update<T>(n, h, x, e, k, x_new, e_new);
}

// One step with or without compensation (IntegratorOptions::compensated); e_new = 0 without.
template <class T = Rk87Tableau, class S, class Rhs>
SENS_HD inline void stages_update(Rhs& f, int n, double t, double h, bool compensated, const S* x, const S* e, S* x_new,
                                  S* e_new, S* k, S* y) {
  if (compensated) {
    stages_compensated<T>(f, n, t, h, x, e, x_new, e_new, k, y);
  } else {
    stages<T>(f, n, t, h, x, x_new, k, y);
    for (int i = 0; i < n; ++i) e_new[i] = S(0.0);
  }
}

// The scaled error norm of a step whose stages are in k (see the top of this file).
template <class T = Rk87Tableau, class S>
SENS_HD inline double error_norm(int n, int n_err, double h, const S* x, const S* x_new, const S* k,
                                 const IntegratorOptions& opt) {
  return detail::error_norm<T>(detail::make_int_seq<T::e_nnz>{}, n, n_err, h, x, x_new, k, opt);
}

// One step from (t, x) with signed size h, returning the increment dx = h * sum_s b_s k_s instead
// of x + dx: its value part is what the state step adds (x_new = x + dx, the same operations), and
// for a scalar seeded with the identity its derivative parts are d x_new / d x - I and
// d^2 x_new / d x^2 at full relative precision (forming I + small would round the small part to
// the absolute precision of 1). Used by the per-step maps of `parallel` and `cuda`.
template <class T = Rk87Tableau, class S, class Rhs>
SENS_HD inline void step_increment(Rhs& f, int n, double t, double h, const S* x, S* dx, S* k, S* y) {
  f(t, x, k);
  detail::stages_from<T, 1>(f, n, t, h, x, k, y);
  detail::increment<T>(n, h, k, dx);
}

// Hairer's starting step (Hairer, Norsett, Wanner, "Solving ODEs I", 2nd ed., Sec. II.4), with the
// RMS norm weighted by sc_i = atol + rtol |x0_i| over the controlled components and p = T::order:
//   d0 = |x0|, d1 = |f0|; h0 = 0.01 d0 / d1 (1e-6 if d0 or d1 < 1e-5);
//   d2 = |f(t0 + h0, x0 + h0 f0) - f0| / h0;
//   h1 = (0.01 / max(d1, d2))^(1/(p+1))  (max(1e-6, 1e-3 h0) if max(d1, d2) <= 1e-15);
//   h  = min(100 h0, h1).
// Returns |h|; f0 = k (stage 0) must hold f(t0, x0). Uses y and stage 1 of k as scratch.
template <class T = Rk87Tableau, class S, class Rhs>
SENS_HD inline double starting_step(Rhs& f, int n, int n_err, double t0, double dir, double h_cap, const S* x0,
                                    const IntegratorOptions& opt, S* k, S* y, long& evals) {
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

  for (int i = 0; i < n; ++i) y[i] = x0[i] + (dir * h0) * f0[i];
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
  const double h1 = dmax <= 1e-15 ? detail::max_of(1e-6, 1e-3 * h0) : detail::kth_root<T::order + 1>(0.01 / dmax);
  return detail::min_of(detail::min_of(100.0 * h0, h1), h_cap);
}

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
template <class T = Rk87Tableau, class S, class Rhs>
SENS_HD inline bool begin(Rhs& f, int n, int n_err, double t0, double tf, const S* x0, const IntegratorOptions& opt,
                          S* work, Integration<S>& it) {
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
  for (int i = 0; i < n; ++i) {
    it.xc[i] = x0[i];
    it.ec[i] = S(0.0);
  }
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
                                                   it.k, it.y, it.st.rhs_evaluations);
  it.running = true;
  return true;
}

// One attempt of a running integration: a step of the size the controller wants, accepted (the
// observer hears of it and the state moves on) or rejected (the size shrinks), or the end (tf
// reached, underflow, too many steps, a non-finite value, the observer's stop). Returns
// it.running. The outcomes are those of the top of this file.
template <class T = Rk87Tableau, class S, class Rhs, class Observer>
SENS_HD inline bool attempt(Rhs& f, int n, int n_err, const IntegratorOptions& opt, Integration<S>& it, Observer& obs) {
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
                   it.en, it.k, it.y);
  st.rhs_evaluations += T::stages - 1;
  const double err = error_norm<T>(n, n_err, hs, static_cast<const S*>(it.xc), static_cast<const S*>(it.xn),
                                   static_cast<const S*>(it.k), opt);
  const double h_used = detail::magnitude(hs);
  if (err <= 1.0 && detail::values_finite(n, it.xn)) {  // accepted (false for NaN)
    if (!detail::parts_finite(n, it.xn)) {              // finite values, non-finite derivative parts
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
    double fac = err == 0.0
                     ? opt.fac_max
                     : detail::clamp_to(opt.safety * detail::inverse_error_root<T>(err), opt.fac_min, opt.fac_max);
    if (it.after_reject) fac = detail::min_of(fac, 1.0);
    it.h = h_used * fac;
    it.after_reject = false;
    it.reject_non_finite = false;
  } else {  // rejected; stage 0 of k = f(t, x) is still valid
    ++st.rejected_steps;
    it.reject_non_finite = !::sens::detail::is_finite(err) || !detail::values_finite(n, it.xn);
    const double fac = it.reject_non_finite
                           ? opt.fac_min
                           : detail::max_of(opt.fac_min, opt.safety * detail::inverse_error_root<T>(err));
    it.h = h_used * fac;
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
// t_end = t_j + h_j). The arguments are not checked here (the host
// driver rk87_integrate does); numerical outcomes are reported in the returned stats.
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

}  // namespace rk87
SENS_END_NAMESPACE
