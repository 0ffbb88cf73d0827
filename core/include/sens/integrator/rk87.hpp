// sens: the adaptive Prince-Dormand RK8(7)13M integrator, templated on the scalar type S.
//
// S is double, std::complex<double>, sens::Dual<N>, sens::HyperDual<N> or sens::HyperPair: the
// same stepper propagates a plain state, a complex-step state, or a state carrying derivative
// parts. The right-hand side is any callable
//
//     f(double t, const S* x, S* dxdt)
//
// (no base class; it is a template parameter, so the call is inlined). The tableau is in
// rk87_tableau.hpp (Prince & Dormand 1981, the seed paper's "ODE 78").
//
// Step-size control (error per step, local extrapolation: the 8th-order solution is propagated).
// With est_i = h * sum_s (b_s - bhat_s) k_s,i the embedded error estimate, the error norm of a step
// is the max norm over the n_err controlled components, from real parts only:
//
//     err = max_{i < n_err} |value(est_i)| / (atol + rtol * max(|value(x_i)|, |value(x_new_i)|))
//
// The step is accepted iff err <= 1. Since est = O(h^8), the next step size is
//
//     h_new = h * clamp(safety * err^(-1/8), fac_min, fac_max)
//
// (err = 0 gives fac_max), except that the step right after a rejection may not grow
// (h_new <= h), and a rejected step is retried with h * max(fac_min, safety * err^(-1/8)).
// A step whose error norm is not finite (a stage produced Inf/NaN) is rejected with fac_min.
// h_new is further capped by max_step when that is set. The final step is shortened (or stretched
// by at most 1%, which avoids a tiny last step) so that it lands exactly on tf.
//
// Every control decision is a plain double computed from real parts, and the step-size floor
// below uses only t: a dual / hyper-dual / complex / augmented run (state + STM + STT, with the
// state as the first n_err components) therefore takes exactly the same steps as the state-only
// double run, as long as the rhs gives the same real parts.
//
// Outcomes (IntegrationStatus):
//   success              reached tf; x holds x(tf).
//   non_finite           the derivative at the start of a step (an accepted point, or t0) is not
//                        finite; t_end is that time. Also reported when the step size underflows
//                        (see below) while the last rejection was caused by non-finite stage values:
//                        the rhs cannot be evaluated beyond t_end.
//   step_size_underflow  the controller asked for |h| < max(min_step, 16 eps |t|); t_end = t.
//   too_many_steps       accepted + rejected steps would exceed max_steps; t_end = t.
// On every outcome x holds the last accepted state, i.e. the state at t_end.
//
// Non-finite values: the real part of every stage derivative is checked right after the rhs call;
// the step stops at the first non-finite stage (counted in rhs_evaluations as far as it went).
//
// Performance: the workspace allocates once (resize); a step allocates nothing. The stage
// combinations are unrolled at compile time over the nonzero tableau entries only, one tight loop
// over the components per stage (restrict-qualified, so it vectorises for S = double at -O2). For
// the sens scalar families (complex, Dual, HyperDual, HyperPair: plain arrays of doubles on which
// s * x and x + y act part by part) the same loop runs over the flat array of doubles, which gives
// the same bits as the operator path and is about 3x faster for Dual<6>. The error combination runs
// over the n_err controlled components on their real parts only.
//
// Bit-for-bit agreement between scalar types relies on IEEE semantics without FMA contraction
// (the project builds with -ffp-contract=off; -march=native with contraction on does break the
// complex-step test) and without -ffast-math (the non-finite checks rely on that too).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sens/config.hpp>
#include <sens/integrator/rk87_tableau.hpp>
#include <sens/scalar/scalar_traits.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

SENS_BEGIN_NAMESPACE

// Options of the adaptive driver. Defaults are those of the seed paper's runs (unitless
// tolerance 1e-14).
struct IntegratorOptions {
  double rtol = 1e-14;          // relative tolerance (>= 0)
  double atol = 1e-14;          // absolute tolerance (>= 0; rtol + atol > 0)
  long max_steps = 50'000'000;  // limit on accepted + rejected steps
  double min_step = 0.0;        // absolute floor on |h|; 0 means only the rounding floor 16 eps |t|
  double initial_step = 0.0;    // |h| of the first try; 0: Hairer's starting-step heuristic
  double max_step = 0.0;        // cap on |h|; 0 means unlimited
  double safety = 0.9;          // in (0, 1]
  double fac_min = 0.2;         // in (0, 1]: strongest shrink per step
  double fac_max = 5.0;         // >= 1: strongest growth per step
};

enum class IntegrationStatus { success, step_size_underflow, too_many_steps, non_finite };

struct IntegrationStats {
  IntegrationStatus status = IntegrationStatus::success;
  long steps = 0;  // accepted steps
  long rejected_steps = 0;
  long rhs_evaluations = 0;
  double t_end = 0.0;      // where it stopped (tf on success)
  double last_step = 0.0;  // signed size of the last accepted step (0 if none)
};

// Buffers of one integration: the 13 stage derivatives k[s][0..n), the stage state, and two state
// buffers the driver swaps between steps. resize(n) allocates only when n exceeds the capacity.
template <class S>
class Rk87Workspace {
 public:
  Rk87Workspace() = default;
  explicit Rk87Workspace(int n) { resize(n); }

  void resize(int n) {
    if (n < 0)
      throw std::invalid_argument("sens::Rk87Workspace::resize: n must be >= 0, but a value of " + std::to_string(n) +
                                  " was detected instead");
    const std::size_t need = static_cast<std::size_t>(n) * buffer_count;
    if (need > m_buf.size()) m_buf.resize(need);
    m_n = n;
  }
  [[nodiscard]] int size() const { return m_n; }

  // Stage s (0..12) derivative, stored contiguously: k(s) == k(0) + s * size().
  S* k(int s) { return m_buf.data() + static_cast<std::size_t>(s) * m_n; }
  const S* k(int s) const { return m_buf.data() + static_cast<std::size_t>(s) * m_n; }
  S* stage_state() { return k(13); }
  S* state_a() { return k(14); }
  S* state_b() { return k(15); }

 private:
  static constexpr std::size_t buffer_count = 16;
  int m_n = 0;
  std::vector<S> m_buf;
};

namespace detail {

// Row r of the combination table: r = 1..12 is row r of a (the input of stage r), r = 13 is b.
// Q-th nonzero weight of row r and its column.
template <int R>
constexpr int rk87_nnz() {
  return R == 13 ? Rk87Tableau::b_nnz : Rk87Tableau::a_nnz[R];
}
template <int R, int Q>
inline constexpr int rk87_col = R == 13 ? Rk87Tableau::b_cols[Q] : Rk87Tableau::a_cols[R][Q];
template <int R, int Q>
inline constexpr double rk87_w = R == 13 ? Rk87Tableau::b[rk87_col<R, Q>] : Rk87Tableau::a[R][rk87_col<R, Q>];
template <int Q>
inline constexpr double rk87_err_w = Rk87Tableau::e[Rk87Tableau::e_cols[Q]];

// Number of doubles in S if S is one of the sens scalar families (a ScalarTraits specialisation:
// double, std::complex<double>, Dual, HyperDual, HyperPair) laid out as a plain array of doubles,
// else 0. On these types the only operations of a stage combination, s * x and x + y with s a
// double, act part by part with exactly the double operations of the value part, so the
// combination may run on the flat double array instead: the same bits, but one tight vectorisable
// loop instead of a loop over small structs and their temporaries.
template <class S>
constexpr int rk87_flat_width() {
  if constexpr (requires { ScalarTraits<S>::width; } && std::is_trivially_copyable_v<S> &&
                std::is_standard_layout_v<S> && sizeof(S) % sizeof(double) == 0 && alignof(S) == alignof(double)) {
    return static_cast<int>(sizeof(S) / sizeof(double));
  } else {
    return 0;
  }
}

// y_i = x_i + h * sum_q w_q k_{col_q, i} over the nonzero entries of row R, summed in column order.
// k holds the stages with stride n: stage j at k + j * n.
template <int R, class S, int... Q>
inline void rk87_combine(std::integer_sequence<int, Q...> cols, int n, double h, const S* __restrict__ x,
                         const S* __restrict__ k, S* __restrict__ y) {
  constexpr int width = rk87_flat_width<S>();
  if constexpr (width > 0 && !std::is_same_v<S, double>) {
    rk87_combine<R>(cols, n * width, h, reinterpret_cast<const double*>(x), reinterpret_cast<const double*>(k),
                    reinterpret_cast<double*>(y));
  } else {
    for (int i = 0; i < n; ++i) {
      const S sum = (... + (rk87_w<R, Q> * k[rk87_col<R, Q> * n + i]));
      y[i] = x[i] + h * sum;
    }
  }
}

// True iff the real parts of v[0..n) are all finite.
template <class S>
inline bool values_finite(int n, const S* v) {
  bool ok = true;
  for (int i = 0; i < n; ++i) ok &= std::isfinite(value(v[i]));
  return ok;
}

// Stage R (1..12): its input state from row R of a, then k_R = f(t + c_R h, y).
template <int R, class S, class Rhs>
inline bool rk87_stage(Rhs& f, int n, double t, double h, const S* x, Rk87Workspace<S>& ws, long& evals) {
  S* y = ws.stage_state();
  rk87_combine<R>(std::make_integer_sequence<int, rk87_nnz<R>()>{}, n, h, x, ws.k(0), y);
  S* kr = ws.k(R);
  f(t + Rk87Tableau::c[R] * h, static_cast<const S*>(y), kr);
  ++evals;
  return values_finite(n, kr);
}

template <class S, class Rhs, int... R>
inline bool rk87_stage_sweep(std::integer_sequence<int, R...>, Rhs& f, int n, double t, double h, const S* x,
                             Rk87Workspace<S>& ws, long& evals) {
  return (rk87_stage<R + 1>(f, n, t, h, x, ws, evals) && ...);  // stops at the first non-finite stage
}

// Stages 1..12 and the 8th-order solution, given ws.k(0) = f(t, x). Returns false (x_new unset)
// if a stage derivative has a non-finite real part.
template <class S, class Rhs>
inline bool rk87_stages(Rhs& f, int n, double t, double h, const S* x, S* x_new, Rk87Workspace<S>& ws, long& evals) {
  if (!rk87_stage_sweep(std::make_integer_sequence<int, 12>{}, f, n, t, h, x, ws, evals)) return false;
  rk87_combine<13>(std::make_integer_sequence<int, Rk87Tableau::b_nnz>{}, n, h, x, ws.k(0), x_new);
  return true;
}

// The scaled max-norm of the embedded error estimate (see the top of this file), over the first
// n_err components and from real parts only. NaN if any part of it is NaN.
template <class S, int... Q>
inline double rk87_error_norm(std::integer_sequence<int, Q...>, int n, int n_err, double h, const S* x, const S* x_new,
                              const S* k, const IntegratorOptions& opt) {
  double norm = 0.0;
  for (int i = 0; i < n_err; ++i) {
    const double est = h * (... + (rk87_err_w<Q> * value(k[Rk87Tableau::e_cols[Q] * n + i])));
    const double scale = opt.atol + opt.rtol * std::max(std::fabs(value(x[i])), std::fabs(value(x_new[i])));
    const double ratio = est == 0.0 ? 0.0 : std::fabs(est) / scale;
    if (!(ratio <= norm)) norm = ratio;  // also picks up a NaN, which then sticks
  }
  return norm;
}

template <class S>
inline double rk87_error_norm(int n, int n_err, double h, const S* x, const S* x_new, const S* k,
                              const IntegratorOptions& opt) {
  return rk87_error_norm(std::make_integer_sequence<int, Rk87Tableau::e_nnz>{}, n, n_err, h, x, x_new, k, opt);
}

// err^(-1/8) as three square roots (cheaper than pow, same value to rounding).
inline double inverse_eighth_root(double err) { return 1.0 / std::sqrt(std::sqrt(std::sqrt(err))); }

// Hairer's starting step (Hairer, Norsett, Wanner, "Solving ODEs I", 2nd ed., Sec. II.4), with the
// RMS norm weighted by sc_i = atol + rtol |x0_i| over the controlled components and p = 8:
//   d0 = |x0|, d1 = |f0|; h0 = 0.01 d0 / d1 (1e-6 if d0 or d1 < 1e-5);
//   d2 = |f(t0 + h0, x0 + h0 f0) - f0| / h0;
//   h1 = (0.01 / max(d1, d2))^(1/(p+1))  (max(1e-6, 1e-3 h0) if max(d1, d2) <= 1e-15);
//   h  = min(100 h0, h1).
// Returns |h|; f0 = ws.k(0) must hold f(t0, x0). Uses the stage-state buffer and k(1) as scratch.
template <class S, class Rhs>
inline double rk87_starting_step(Rhs& f, int n, int n_err, double t0, double dir, double h_cap, const S* x0,
                                 const IntegratorOptions& opt, Rk87Workspace<S>& ws, long& evals) {
  const S* f0 = ws.k(0);
  double d0 = 0.0, d1 = 0.0;
  for (int i = 0; i < n_err; ++i) {
    const double sc = opt.atol + opt.rtol * std::fabs(value(x0[i]));
    if (sc == 0.0) continue;  // atol = 0 and x0_i = 0: no scale for this component
    const double u = value(x0[i]) / sc, v = value(f0[i]) / sc;
    d0 += u * u;
    d1 += v * v;
  }
  d0 = std::sqrt(d0 / n_err);
  d1 = std::sqrt(d1 / n_err);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = std::min(h0, h_cap);

  S* x1 = ws.stage_state();
  for (int i = 0; i < n; ++i) x1[i] = x0[i] + (dir * h0) * f0[i];
  S* f1 = ws.k(1);
  f(t0 + dir * h0, static_cast<const S*>(x1), f1);
  ++evals;
  double d2 = 0.0;
  for (int i = 0; i < n_err; ++i) {
    const double sc = opt.atol + opt.rtol * std::fabs(value(x0[i]));
    if (sc == 0.0) continue;
    const double w = (value(f1[i]) - value(f0[i])) / sc;
    d2 += w * w;
  }
  d2 = std::sqrt(d2 / n_err) / h0;
  if (!std::isfinite(d2)) return h0;  // the probe left the domain of f: start small, let control shrink
  const double dmax = std::max(d1, d2);
  const double h1 = dmax <= 1e-15 ? std::max(1e-6, 1e-3 * h0) : std::pow(0.01 / dmax, 1.0 / 9.0);
  return std::min({100.0 * h0, h1, h_cap});
}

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
}

struct NoObserver {
  template <class... A>
  void operator()(A&&...) const {}
};

}  // namespace detail

// One RK8(7)13M step from (t, x) with signed step h: writes the 8th-order solution to x_new and,
// when err_out != nullptr, the scaled error norm (top of this file) over the first n_err
// components. Returns false (and *err_out = NaN) if the rhs produced a non-finite real part;
// x_new is then unspecified. Requires ws.size() >= n; x_new must not alias x or the workspace.
template <class S, class Rhs>
bool rk87_step(Rhs& f, int n, double t, double h, const S* x, S* x_new, int n_err, const IntegratorOptions& opt,
               double* err_out, Rk87Workspace<S>& ws) {
  long evals = 0;
  f(t, x, ws.k(0));
  bool ok = detail::values_finite(n, ws.k(0)) && detail::rk87_stages(f, n, t, h, x, x_new, ws, evals);
  if (err_out != nullptr)
    *err_out =
        ok ? detail::rk87_error_norm(n, n_err, h, x, x_new, ws.k(0), opt) : std::numeric_limits<double>::quiet_NaN();
  return ok;
}

// Adaptive integration of x (n components, in/out) from t0 to tf (tf < t0 integrates backwards;
// tf == t0 returns at once with 0 steps). Step-size control uses the real parts of the first n_err
// components. obs(double t_j, double h_j, const S* x_j, const S* x_j_plus_1) is called after each
// accepted step, x_j being the state at the start of the step; the pointers are valid during the
// call only. Throws std::invalid_argument on invalid arguments; numerical outcomes are reported in
// the returned stats (see the top of this file).
template <class S, class Rhs, class Observer>
IntegrationStats rk87_integrate(Rhs& f, int n, int n_err, double t0, double tf, S* x, const IntegratorOptions& opt,
                                Rk87Workspace<S>& ws, Observer&& obs) {
  detail::rk87_validate(n, n_err, t0, tf, opt);
  IntegrationStats st;
  st.t_end = t0;
  if (tf == t0) return st;
  ws.resize(n);

  const double dir = tf > t0 ? 1.0 : -1.0;
  const double span = std::fabs(tf - t0);
  const double cap = opt.max_step > 0.0 ? std::min(opt.max_step, span) : span;
  constexpr double eps = std::numeric_limits<double>::epsilon();

  S* xc = ws.state_a();
  S* xn = ws.state_b();
  std::copy(x, x + n, xc);
  double t = t0;

  f(t, static_cast<const S*>(xc), ws.k(0));
  ++st.rhs_evaluations;
  if (!detail::values_finite(n, ws.k(0))) {
    st.status = IntegrationStatus::non_finite;
    return st;
  }
  double h = opt.initial_step > 0.0 ? std::min(opt.initial_step, cap)
                                    : detail::rk87_starting_step(f, n, n_err, t0, dir, cap, static_cast<const S*>(xc),
                                                                 opt, ws, st.rhs_evaluations);

  bool after_reject = false, reject_non_finite = false;
  for (;;) {
    // h is the magnitude the controller wants for this attempt.
    if (!(h >= std::max(opt.min_step, 16.0 * eps * std::fabs(t)))) {  // a NaN h counts as an underflow
      st.status = reject_non_finite ? IntegrationStatus::non_finite : IntegrationStatus::step_size_underflow;
      break;
    }
    if (st.steps + st.rejected_steps >= opt.max_steps) {
      st.status = IntegrationStatus::too_many_steps;
      break;
    }
    const double remaining = tf - t;
    const bool last = 1.01 * h >= std::fabs(remaining);
    const double hs = last ? remaining : dir * h;

    const bool ok = detail::rk87_stages(f, n, t, hs, static_cast<const S*>(xc), xn, ws, st.rhs_evaluations);
    const double err = ok ? detail::rk87_error_norm(n, n_err, hs, static_cast<const S*>(xc), static_cast<const S*>(xn),
                                                    static_cast<const S*>(ws.k(0)), opt)
                          : std::numeric_limits<double>::quiet_NaN();
    const double h_used = std::fabs(hs);
    if (err <= 1.0) {  // accepted (false for NaN)
      obs(t, hs, static_cast<const S*>(xc), static_cast<const S*>(xn));
      std::swap(xc, xn);
      t = last ? tf : t + hs;
      ++st.steps;
      st.last_step = hs;
      if (last) break;
      f(t, static_cast<const S*>(xc), ws.k(0));
      ++st.rhs_evaluations;
      if (!detail::values_finite(n, ws.k(0))) {
        st.status = IntegrationStatus::non_finite;
        break;
      }
      double fac = err == 0.0 ? opt.fac_max
                              : std::clamp(opt.safety * detail::inverse_eighth_root(err), opt.fac_min, opt.fac_max);
      if (after_reject) fac = std::min(fac, 1.0);
      h = h_used * fac;
      after_reject = false;
      reject_non_finite = false;
    } else {  // rejected; k(0) = f(t, x) is still valid
      ++st.rejected_steps;
      reject_non_finite = !std::isfinite(err);
      const double fac =
          reject_non_finite ? opt.fac_min : std::max(opt.fac_min, opt.safety * detail::inverse_eighth_root(err));
      h = h_used * fac;
      after_reject = true;
    }
    if (opt.max_step > 0.0) h = std::min(h, opt.max_step);
  }
  st.t_end = t;
  std::copy(xc, xc + n, x);
  return st;
}

template <class S, class Rhs>
IntegrationStats rk87_integrate(Rhs& f, int n, int n_err, double t0, double tf, S* x, const IntegratorOptions& opt,
                                Rk87Workspace<S>& ws) {
  return rk87_integrate(f, n, n_err, t0, tf, x, opt, ws, detail::NoObserver{});
}

// Replays a recorded mesh: step j goes from t[j] with signed size h[j], j = 0..m-1, with no step
// control (used by finite differences on a frozen mesh, and to recompute a trajectory bit for bit).
// Stops with non_finite (t_end = t[j], x = the state at t[j]) if a derivative is not finite;
// otherwise t_end = t[m-1] + h[m-1].
template <class S, class Rhs>
IntegrationStats rk87_integrate_on_mesh(Rhs& f, int n, const double* t, const double* h, long m, S* x,
                                        Rk87Workspace<S>& ws) {
  if (n < 1)
    throw std::invalid_argument("sens::rk87_integrate_on_mesh: n must be >= 1, but a value of " + std::to_string(n) +
                                " was detected instead");
  if (m < 0)
    throw std::invalid_argument("sens::rk87_integrate_on_mesh: m must be >= 0, but a value of " + std::to_string(m) +
                                " was detected instead");
  IntegrationStats st;
  st.t_end = m > 0 ? t[0] : 0.0;
  ws.resize(n);
  S* xc = ws.state_a();
  S* xn = ws.state_b();
  std::copy(x, x + n, xc);
  for (long j = 0; j < m; ++j) {
    st.t_end = t[j];
    f(t[j], static_cast<const S*>(xc), ws.k(0));
    ++st.rhs_evaluations;
    if (!detail::values_finite(n, ws.k(0)) ||
        !detail::rk87_stages(f, n, t[j], h[j], static_cast<const S*>(xc), xn, ws, st.rhs_evaluations)) {
      st.status = IntegrationStatus::non_finite;
      break;
    }
    std::swap(xc, xn);
    ++st.steps;
    st.last_step = h[j];
    st.t_end = t[j] + h[j];
  }
  std::copy(xc, xc + n, x);
  return st;
}

SENS_END_NAMESPACE
