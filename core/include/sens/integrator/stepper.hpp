// sens: the stage algebra of the adaptive embedded explicit Runge-Kutta integrator (namespace
// sens::erk), templated on the tableau T and the scalar type S. With controller.hpp (step-size
// control) and driver.hpp (the adaptive driver) it is the ONE source of the integrator's
// arithmetic, compiled by g++ for the host (integrate.hpp, every CPU backend) and by NVRTC for the
// device kernels (backends/cuda): no standard header, no heap, every function SENS_HD; the caller
// owns the storage. The three parts are Boost.Odeint's: a stepper (this file: the stages of one
// step of a tableau and its error estimate), a controller (accept or reject, the next size) and a
// driver (the loop of attempts and its outcomes).
//
// T is a tableau type (stages, order p, embedded_order q, c, a, b, bhat, e and the nonzero
// patterns a_nnz/a_cols, b_nnz/b_cols, e_nnz/e_cols): Rk87Tableau, the Prince-Dormand RK8(7)13M
// pair (rk87_tableau.hpp, the GPU paper's "ODE 78", the default: sens::Method::rk87), or
// Verner98Tableau, Verner's 9(8) pair (verner98_tableau.hpp, sens::Method::verner98). Every
// function takes T as its first template parameter, defaulting to Rk87Tableau.
//
// S is double, std::complex<double>, sens::Dual<N>, sens::HyperDual<N> or sens::HyperPair: the
// same stepper propagates a plain state, a complex-step state, or a state carrying derivative
// parts. The right-hand side is any callable f(double t, const S* x, S* dxdt) (a template
// parameter, so the call is inlined).
//
// The error estimate of a step is est_i = h * sum_s (b_s - bhat_s) k_s,i (local extrapolation:
// the order-p solution is propagated), and its scaled max norm over the first n_err components,
// from real parts only, is
//
//     err = max_{i < n_err} |value(est_i)| / (atol + rtol * max(|value(x_i)|, |value(x_new_i)|)).
//
// The update x_new = x + h sum_s b_s k_s is compensated by default (IntegratorOptions::compensated,
// detail::compensated_update): the driver carries the rounding error of the last update in a
// second buffer and adds it to the next increment, in every part of S.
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
namespace erk {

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
// Element i of the flat loops below (also what the GPU batch's group algebra computes per element).
template <class T, int R>
SENS_HD_INLINE double combine_element(int m, double h, const double* __restrict__ xf, const double* __restrict__ kf,
                                      int i) {
  return xf[i] + h * row_sum<T, R>(kf, m, i);
}
template <class T>
SENS_HD_INLINE void compensated_element(int m, double h, const double* __restrict__ xf, const double* __restrict__ ef,
                                        const double* __restrict__ kf, double* __restrict__ yf,
                                        double* __restrict__ enf, int i) {
  const double d = h * row_sum<T, T::stages>(kf, m, i) + ef[i];
  yf[i] = xf[i] + d;
  enf[i] = (xf[i] - yf[i]) + d;
}

template <class T, int R>
SENS_HOST_CLONES SENS_HD inline void combine_flat(int m, double h, const double* __restrict__ xf,
                                                  const double* __restrict__ kf, double* __restrict__ yf) {
  for (int i = 0; i < m; ++i) yf[i] = combine_element<T, R>(m, h, xf, kf, i);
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
  for (int i = 0; i < m; ++i) compensated_element<T>(m, h, xf, ef, kf, yf, enf, i);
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
template <class T, int R, class S, class Rhs, class A>
SENS_HD inline void stages_from(Rhs& f, int n, double t, double h, const S* x, S* k, S* y, const A& alg) {
  if constexpr (R < T::stages) {
    alg.template combine<T, R>(n, h, x, k, y);
    f(t + T::c[R] * h, static_cast<const S*>(y), k + R * n);
    stages_from<T, R + 1>(f, n, t, h, x, k, y, alg);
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

// The scaled max-norm of the embedded error estimate (the top of this file), over the first
// n_err components and from real parts only. NaN if any part of it is NaN.
// |est_i| / scale_i for component i (0 where the estimate is 0).
template <class T, class S, int... Q>
SENS_HD_INLINE double error_ratio(IntSeq<Q...>, int n, int i, double h, const S* x, const S* x_new, const S* k,
                                  const IntegratorOptions& opt) {
  const double est = h * (... + (error_weight<T, Q>() * value(k[T::e_cols[Q] * n + i])));
  const double scale = opt.atol + opt.rtol * max_of(magnitude(value(x[i])), magnitude(value(x_new[i])));
  return est == 0.0 ? 0.0 : magnitude(est) / scale;
}
// The larger of two ratios, NaN if either is NaN: a max that a NaN cannot leave, whatever the
// order (so that a split norm is the serial one).
SENS_HD_INLINE double max_or_nan(double norm, double ratio) {
  if (norm != norm) return norm;
  return ratio <= norm ? norm : ratio;  // also picks up a NaN ratio
}
template <class T, class S, int... Q>
SENS_HD inline double error_norm(IntSeq<Q...> q, int n, int n_err, double h, const S* x, const S* x_new, const S* k,
                                 const IntegratorOptions& opt) {
  double norm = 0.0;
  for (int i = 0; i < n_err; ++i) norm = max_or_nan(norm, error_ratio<T>(q, n, i, h, x, x_new, k, opt));
  return norm;
}

}  // namespace detail

// The algebra (Boost.Odeint's word) that runs the integrator's operations on whole vectors of n
// scalars: where the loops of the stage combinations, the updates and the copies run. Every CPU
// path uses SerialAlgebra, the loops above in the calling thread. The GPU batch spreads the same
// operations, element by element, over the threads of a group that share one workspace
// (backends/cuda/kernels/group_kernel.hpp), so both compute the same bits. An algebra provides
// combine<T, R>, compensated_update<T>, assign, zero, axpy, parts_finite and error_norm<T> with
// SerialAlgebra's signatures.
struct SerialAlgebra {
  template <class T, int R, class S>
  SENS_HD void combine(int n, double h, const S* x, const S* k, S* y) const {
    detail::combine<T, R>(n, h, x, k, y);
  }
  template <class T, class S>
  SENS_HD void compensated_update(int n, double h, const S* x, const S* e, const S* k, S* x_new, S* e_new) const {
    detail::compensated_update<T>(n, h, x, e, k, x_new, e_new);
  }
  template <class S>
  SENS_HD void assign(int n, const S* from, S* to) const {
    for (int i = 0; i < n; ++i) to[i] = from[i];
  }
  template <class S>
  SENS_HD void zero(int n, S* to) const {
    for (int i = 0; i < n; ++i) to[i] = S(0.0);
  }
  // y_i = x_i + a f_i (the starting step's probe).
  template <class S>
  SENS_HD void axpy(int n, const S* x, double a, const S* f, S* y) const {
    for (int i = 0; i < n; ++i) y[i] = x[i] + a * f[i];
  }
  // Whether every part (value and derivatives) of v[0..n) is finite.
  template <class S>
  SENS_HD bool parts_finite(int n, const S* v) const {
    return detail::parts_finite(n, v);
  }
  // The scaled error norm of a step (error_norm below).
  template <class T, class S>
  SENS_HD double error_norm(int n, int n_err, double h, const S* x, const S* x_new, const S* k,
                            const IntegratorOptions& opt) const {
    return detail::error_norm<T>(detail::make_int_seq<T::e_nnz>{}, n, n_err, h, x, x_new, k, opt);
  }
};

// Stages 1..T::stages-1 and the propagated solution x_new = x + h sum_s b_s k_s, given k = f(t, x)
// in stage 0. k holds T::stages * n scalars, y n scalars (the stage state).
template <class T = Rk87Tableau, class S, class Rhs, class A = SerialAlgebra>
SENS_HD inline void stages(Rhs& f, int n, double t, double h, const S* x, S* x_new, S* k, S* y, const A& alg = A{}) {
  detail::stages_from<T, 1>(f, n, t, h, x, k, y, alg);
  alg.template combine<T, T::stages>(n, h, x, k, x_new);
}

// The same stages, then the compensated propagated solution (detail::compensated_update): x_new =
// x + (h sum_s b_s k_s + e), e_new its rounding error. e, e_new: n scalars each (e = 0 at the
// start of an integration).
template <class T = Rk87Tableau, class S, class Rhs, class A = SerialAlgebra>
SENS_HD inline void stages_compensated(Rhs& f, int n, double t, double h, const S* x, const S* e, S* x_new, S* e_new,
                                       S* k, S* y, const A& alg = A{}) {
  detail::stages_from<T, 1>(f, n, t, h, x, k, y, alg);
  alg.template compensated_update<T>(n, h, x, e, k, x_new, e_new);
}

// One step with or without compensation (IntegratorOptions::compensated); e_new = 0 without.
template <class T = Rk87Tableau, class S, class Rhs, class A = SerialAlgebra>
SENS_HD inline void stages_update(Rhs& f, int n, double t, double h, bool compensated, const S* x, const S* e, S* x_new,
                                  S* e_new, S* k, S* y, const A& alg = A{}) {
  if (compensated) {
    stages_compensated<T>(f, n, t, h, x, e, x_new, e_new, k, y, alg);
  } else {
    stages<T>(f, n, t, h, x, x_new, k, y, alg);
    alg.zero(n, e_new);
  }
}

// The scaled error norm of a step whose stages are in k (the top of this file).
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
  detail::stages_from<T, 1>(f, n, t, h, x, k, y, SerialAlgebra{});
  detail::increment<T>(n, h, k, dx);
}

}  // namespace erk
SENS_END_NAMESPACE
