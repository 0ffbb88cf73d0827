// sens: dual numbers with N derivative directions, for exact first derivatives (forward mode).
//
// A dual number is x = v + sum_j d[j] eps_j with eps_i eps_j = 0 for every pair (i, j). Because
// the products of the infinitesimals vanish, the Taylor series of a smooth f stops after the
// first-order term:
//
//   f(v + sum_j d[j] eps_j) = f(v) + f'(v) sum_j d[j] eps_j,
//
// so evaluating a program on dual numbers carries the exact directional derivatives d[j] next to
// the value, with no truncation error and no step size. Worked example with N = 2: seed
// x = 3 + 1 eps_0 and y = 2 + 1 eps_1; then
//
//   x * y       = 6 + 2 eps_0 + 3 eps_1             (d(xy)/dx = y, d(xy)/dy = x)
//   sin(x * y)  = sin(6) + cos(6) (2 eps_0 + 3 eps_1).
//
// Each rule below is one small function headed by its first-order expansion, h standing for the
// dual part of the argument. The value part of every result is the very same floating-point
// operation that the plain-double program performs (a.v * b.v, sqrt(a.v), ...), so the real part
// of a dual computation is bit-identical to the double computation; derivative arithmetic may be
// arranged freely. (Bit identity also needs the compiler to contract both programs into FMAs the
// same way: build without FMA contraction, e.g. -ffp-contract=off, when the target has FMA.)
//
// Host, nvcc device code and NVRTC all compile this header: no standard header under NVRTC, every
// function SENS_HD, no heap, no exceptions, no virtuals.
#pragma once

#include "sens/config.hpp"

#ifndef __CUDACC_RTC__
#include <cmath>
#endif

SENS_BEGIN_NAMESPACE

// The plain-double functions, brought into sens so that one unqualified call (`sqrt(x)`) picks
// the double function or the overload for a sens scalar, whichever x is. Under NVRTC the double
// functions are built-ins in the global namespace.
#ifdef __CUDACC_RTC__
using ::abs;
using ::acos;
using ::asin;
using ::atan;
using ::atan2;
using ::cbrt;
using ::cos;
using ::cosh;
using ::exp;
using ::fabs;
using ::hypot;
using ::isfinite;
using ::log;
using ::pow;
using ::sin;
using ::sinh;
using ::sqrt;
using ::tan;
using ::tanh;
#else
using std::abs;
using std::acos;
using std::asin;
using std::atan;
using std::atan2;
using std::cbrt;
using std::cos;
using std::cosh;
using std::exp;
using std::fabs;
using std::hypot;
using std::isfinite;
using std::log;
using std::pow;
using std::sin;
using std::sinh;
using std::sqrt;
using std::tan;
using std::tanh;
#endif

namespace detail {

// isfinite(double) returns bool on the host and int under NVRTC.
SENS_HD inline bool is_finite(double x) { return static_cast<bool>(isfinite(x)); }

}  // namespace detail

template <int N>
struct Dual {
  static_assert(N >= 1, "a dual number needs at least one derivative direction");

  double v;     // value (real part)
  double d[N];  // d[j]: derivative along eps_j

  SENS_HD constexpr Dual() : v(0.0), d{} {}

  // A constant: all derivatives zero. Explicit, so that a literal in templated code is written
  // T(2.0) on purpose and never turns into a dual number silently.
  SENS_HD constexpr explicit Dual(double value) : v(value), d{} {}

  // Assigning a plain double makes a constant (so that `dxdt[i] = 0.0;` works in a model); only the
  // implicit conversion in expressions is refused.
  SENS_HD constexpr Dual& operator=(double value) {
    v = value;
    for (int j = 0; j < N; ++j) d[j] = 0.0;
    return *this;
  }
  SENS_HD constexpr Dual(const Dual&) = default;
  SENS_HD constexpr Dual& operator=(const Dual&) = default;

  // The independent variable number j: value `value`, d[j] = 1.
  SENS_HD static constexpr Dual variable(double value, int j) {
    Dual r(value);
    r.d[j] = 1.0;
    return r;
  }

  SENS_HD constexpr Dual& operator+=(const Dual& b) {
    v += b.v;
    for (int j = 0; j < N; ++j) d[j] += b.d[j];
    return *this;
  }
  SENS_HD constexpr Dual& operator-=(const Dual& b) {
    v -= b.v;
    for (int j = 0; j < N; ++j) d[j] -= b.d[j];
    return *this;
  }
  SENS_HD constexpr Dual& operator*=(const Dual& b) { return *this = *this * b; }
  SENS_HD constexpr Dual& operator/=(const Dual& b) { return *this = *this / b; }

  SENS_HD constexpr Dual& operator+=(double s) {
    v += s;
    return *this;
  }
  SENS_HD constexpr Dual& operator-=(double s) {
    v -= s;
    return *this;
  }
  SENS_HD constexpr Dual& operator*=(double s) { return *this = *this * s; }
  SENS_HD constexpr Dual& operator/=(double s) { return *this = *this / s; }
};

template <int N>
SENS_HD constexpr double value(const Dual<N>& x) {
  return x.v;
}

namespace detail {

// The chain rule for a one-argument function: f(a + h) ~= f(a) + f'(a) h.
template <int N>
SENS_HD constexpr Dual<N> chain(const Dual<N>& a, double f, double df) {
  Dual<N> r;
  r.v = f;
  for (int j = 0; j < N; ++j) r.d[j] = df * a.d[j];
  return r;
}

// The chain rule for a two-argument function: f(a + h, b + k) ~= f(a, b) + f_a h + f_b k.
template <int N>
SENS_HD constexpr Dual<N> chain(const Dual<N>& a, const Dual<N>& b, double f, double fa, double fb) {
  Dual<N> r;
  r.v = f;
  for (int j = 0; j < N; ++j) r.d[j] = fa * a.d[j] + fb * b.d[j];
  return r;
}

// True when x has no dual part (a constant).
template <int N>
SENS_HD constexpr bool is_constant(const Dual<N>& x) {
  for (int j = 0; j < N; ++j)
    if (x.d[j] != 0.0) return false;
  return true;
}

}  // namespace detail

// ---- arithmetic ----------------------------------------------------------------------------

// +(a + h) = a + h
template <int N>
SENS_HD constexpr Dual<N> operator+(const Dual<N>& a) {
  return a;
}

// -(a + h) = -a - h
template <int N>
SENS_HD constexpr Dual<N> operator-(const Dual<N>& a) {
  Dual<N> r;
  r.v = -a.v;
  for (int j = 0; j < N; ++j) r.d[j] = -a.d[j];
  return r;
}

// (a + h) + (b + k) = (a + b) + (h + k)
template <int N>
SENS_HD constexpr Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r;
  r.v = a.v + b.v;
  for (int j = 0; j < N; ++j) r.d[j] = a.d[j] + b.d[j];
  return r;
}

// (a + h) + s = (a + s) + h
template <int N>
SENS_HD constexpr Dual<N> operator+(const Dual<N>& a, double s) {
  Dual<N> r = a;
  r.v = a.v + s;
  return r;
}

// s + (b + k) = (s + b) + k
template <int N>
SENS_HD constexpr Dual<N> operator+(double s, const Dual<N>& b) {
  Dual<N> r = b;
  r.v = s + b.v;
  return r;
}

// (a + h) - (b + k) = (a - b) + (h - k)
template <int N>
SENS_HD constexpr Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r;
  r.v = a.v - b.v;
  for (int j = 0; j < N; ++j) r.d[j] = a.d[j] - b.d[j];
  return r;
}

// (a + h) - s = (a - s) + h
template <int N>
SENS_HD constexpr Dual<N> operator-(const Dual<N>& a, double s) {
  Dual<N> r = a;
  r.v = a.v - s;
  return r;
}

// s - (b + k) = (s - b) - k
template <int N>
SENS_HD constexpr Dual<N> operator-(double s, const Dual<N>& b) {
  Dual<N> r;
  r.v = s - b.v;
  for (int j = 0; j < N; ++j) r.d[j] = -b.d[j];
  return r;
}

// (a + h) (b + k) = a b + (a k + h b)          (the h k term vanishes)
template <int N>
SENS_HD constexpr Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r;
  r.v = a.v * b.v;
  for (int j = 0; j < N; ++j) r.d[j] = a.v * b.d[j] + a.d[j] * b.v;
  return r;
}

// (a + h) s = a s + h s
template <int N>
SENS_HD constexpr Dual<N> operator*(const Dual<N>& a, double s) {
  Dual<N> r;
  r.v = a.v * s;
  for (int j = 0; j < N; ++j) r.d[j] = a.d[j] * s;
  return r;
}

// s (b + k) = s b + s k
template <int N>
SENS_HD constexpr Dual<N> operator*(double s, const Dual<N>& b) {
  Dual<N> r;
  r.v = s * b.v;
  for (int j = 0; j < N; ++j) r.d[j] = s * b.d[j];
  return r;
}

// (a + h) / (b + k) ~= a / b + (h - (a / b) k) / b
template <int N>
SENS_HD constexpr Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r;
  r.v = a.v / b.v;
  const double inv = 1.0 / b.v;
  for (int j = 0; j < N; ++j) r.d[j] = (a.d[j] - r.v * b.d[j]) * inv;
  return r;
}

// (a + h) / s = a / s + h / s
template <int N>
SENS_HD constexpr Dual<N> operator/(const Dual<N>& a, double s) {
  Dual<N> r;
  r.v = a.v / s;
  const double inv = 1.0 / s;
  for (int j = 0; j < N; ++j) r.d[j] = a.d[j] * inv;
  return r;
}

// s / (b + k) ~= s / b - (s / b) k / b
template <int N>
SENS_HD constexpr Dual<N> operator/(double s, const Dual<N>& b) {
  Dual<N> r;
  r.v = s / b.v;
  const double c = -r.v / b.v;
  for (int j = 0; j < N; ++j) r.d[j] = c * b.d[j];
  return r;
}

// ---- comparisons: on the value part only ---------------------------------------------------

template <int N>
SENS_HD constexpr bool operator<(const Dual<N>& a, const Dual<N>& b) {
  return a.v < b.v;
}
template <int N>
SENS_HD constexpr bool operator>(const Dual<N>& a, const Dual<N>& b) {
  return a.v > b.v;
}
template <int N>
SENS_HD constexpr bool operator<=(const Dual<N>& a, const Dual<N>& b) {
  return a.v <= b.v;
}
template <int N>
SENS_HD constexpr bool operator>=(const Dual<N>& a, const Dual<N>& b) {
  return a.v >= b.v;
}
template <int N>
SENS_HD constexpr bool operator==(const Dual<N>& a, const Dual<N>& b) {
  return a.v == b.v;
}
template <int N>
SENS_HD constexpr bool operator!=(const Dual<N>& a, const Dual<N>& b) {
  return a.v != b.v;
}

template <int N>
SENS_HD constexpr bool operator<(const Dual<N>& a, double s) {
  return a.v < s;
}
template <int N>
SENS_HD constexpr bool operator>(const Dual<N>& a, double s) {
  return a.v > s;
}
template <int N>
SENS_HD constexpr bool operator<=(const Dual<N>& a, double s) {
  return a.v <= s;
}
template <int N>
SENS_HD constexpr bool operator>=(const Dual<N>& a, double s) {
  return a.v >= s;
}
template <int N>
SENS_HD constexpr bool operator==(const Dual<N>& a, double s) {
  return a.v == s;
}
template <int N>
SENS_HD constexpr bool operator!=(const Dual<N>& a, double s) {
  return a.v != s;
}

template <int N>
SENS_HD constexpr bool operator<(double s, const Dual<N>& b) {
  return s < b.v;
}
template <int N>
SENS_HD constexpr bool operator>(double s, const Dual<N>& b) {
  return s > b.v;
}
template <int N>
SENS_HD constexpr bool operator<=(double s, const Dual<N>& b) {
  return s <= b.v;
}
template <int N>
SENS_HD constexpr bool operator>=(double s, const Dual<N>& b) {
  return s >= b.v;
}
template <int N>
SENS_HD constexpr bool operator==(double s, const Dual<N>& b) {
  return s == b.v;
}
template <int N>
SENS_HD constexpr bool operator!=(double s, const Dual<N>& b) {
  return s != b.v;
}

// ---- elementary functions ------------------------------------------------------------------

// sqrt(a + h) ~= sqrt(a) + h / (2 sqrt(a))
template <int N>
SENS_HD inline Dual<N> sqrt(const Dual<N>& a) {
  const double s = sqrt(a.v);
  return detail::chain(a, s, 0.5 / s);
}

// cbrt(a + h) ~= cbrt(a) + h / (3 cbrt(a)^2)
template <int N>
SENS_HD inline Dual<N> cbrt(const Dual<N>& a) {
  const double c = cbrt(a.v);
  return detail::chain(a, c, 1.0 / (3.0 * c * c));
}

// exp(a + h) ~= exp(a) + exp(a) h
template <int N>
SENS_HD inline Dual<N> exp(const Dual<N>& a) {
  const double e = exp(a.v);
  return detail::chain(a, e, e);
}

// log(a + h) ~= log(a) + h / a
template <int N>
SENS_HD inline Dual<N> log(const Dual<N>& a) {
  return detail::chain(a, log(a.v), 1.0 / a.v);
}

// sin(a + h) ~= sin(a) + cos(a) h
template <int N>
SENS_HD inline Dual<N> sin(const Dual<N>& a) {
  return detail::chain(a, sin(a.v), cos(a.v));
}

// cos(a + h) ~= cos(a) - sin(a) h
template <int N>
SENS_HD inline Dual<N> cos(const Dual<N>& a) {
  return detail::chain(a, cos(a.v), -sin(a.v));
}

// tan(a + h) ~= tan(a) + (1 + tan(a)^2) h
template <int N>
SENS_HD inline Dual<N> tan(const Dual<N>& a) {
  const double t = tan(a.v);
  return detail::chain(a, t, 1.0 + t * t);
}

// asin(a + h) ~= asin(a) + h / sqrt(1 - a^2)
template <int N>
SENS_HD inline Dual<N> asin(const Dual<N>& a) {
  return detail::chain(a, asin(a.v), 1.0 / sqrt(1.0 - a.v * a.v));
}

// acos(a + h) ~= acos(a) - h / sqrt(1 - a^2)
template <int N>
SENS_HD inline Dual<N> acos(const Dual<N>& a) {
  return detail::chain(a, acos(a.v), -1.0 / sqrt(1.0 - a.v * a.v));
}

// atan(a + h) ~= atan(a) + h / (1 + a^2)
template <int N>
SENS_HD inline Dual<N> atan(const Dual<N>& a) {
  return detail::chain(a, atan(a.v), 1.0 / (1.0 + a.v * a.v));
}

// atan2(b + k, a + h) ~= atan2(b, a) + (a k - b h) / (a^2 + b^2)
template <int N>
SENS_HD inline Dual<N> atan2(const Dual<N>& y, const Dual<N>& x) {
  const double inv = 1.0 / (x.v * x.v + y.v * y.v);
  return detail::chain(y, x, atan2(y.v, x.v), x.v * inv, -y.v * inv);
}

// atan2(b + k, a) ~= atan2(b, a) + a k / (a^2 + b^2)
template <int N>
SENS_HD inline Dual<N> atan2(const Dual<N>& y, double x) {
  const double inv = 1.0 / (y.v * y.v + x * x);  // as HyperDual's atan2, so the two agree bit for bit
  return detail::chain(y, atan2(y.v, x), x * inv);
}

// atan2(b, a + h) ~= atan2(b, a) - b h / (a^2 + b^2)
template <int N>
SENS_HD inline Dual<N> atan2(double y, const Dual<N>& x) {
  const double inv = 1.0 / (y * y + x.v * x.v);
  return detail::chain(x, atan2(y, x.v), -y * inv);
}

// sinh(a + h) ~= sinh(a) + cosh(a) h
template <int N>
SENS_HD inline Dual<N> sinh(const Dual<N>& a) {
  return detail::chain(a, sinh(a.v), cosh(a.v));
}

// cosh(a + h) ~= cosh(a) + sinh(a) h
template <int N>
SENS_HD inline Dual<N> cosh(const Dual<N>& a) {
  return detail::chain(a, cosh(a.v), sinh(a.v));
}

// tanh(a + h) ~= tanh(a) + (1 - tanh(a)^2) h
template <int N>
SENS_HD inline Dual<N> tanh(const Dual<N>& a) {
  const double t = tanh(a.v);
  return detail::chain(a, t, 1.0 - t * t);
}

// |a + h| ~= |a| + sign(a) h, taking sign(0) = +1 (the right derivative).
template <int N>
SENS_HD inline Dual<N> abs(const Dual<N>& a) {
  return detail::chain(a, fabs(a.v), a.v < 0.0 ? -1.0 : 1.0);
}

template <int N>
SENS_HD inline Dual<N> fabs(const Dual<N>& a) {
  return abs(a);
}

// hypot(a + h, b + k) ~= hypot(a, b) + (a h + b k) / hypot(a, b)
template <int N>
SENS_HD inline Dual<N> hypot(const Dual<N>& a, const Dual<N>& b) {
  const double r = hypot(a.v, b.v);
  const double inv = 1.0 / r;
  return detail::chain(a, b, r, a.v * inv, b.v * inv);
}

// hypot(a + h, b) ~= hypot(a, b) + a h / hypot(a, b)
template <int N>
SENS_HD inline Dual<N> hypot(const Dual<N>& a, double b) {
  const double r = hypot(a.v, b);
  const double inv = 1.0 / r;
  return detail::chain(a, r, a.v * inv);
}

// hypot(a, b + k) ~= hypot(a, b) + b k / hypot(a, b)
template <int N>
SENS_HD inline Dual<N> hypot(double a, const Dual<N>& b) {
  const double r = hypot(a, b.v);
  const double inv = 1.0 / r;
  return detail::chain(b, r, b.v * inv);
}

// ---- pow -----------------------------------------------------------------------------------
//
// pow(a + h, p) ~= a^p + p a^(p-1) h                       (exponent constant)
// pow(b, x + k) ~= b^x + b^x log(b) k                      (base constant)
// pow(a + h, x + k) ~= a^x + x a^(x-1) h + a^x log(a) k     (both vary)
//
// The value part is always pow(a, x) of the plain-double program. The derivative formulas are
// evaluated literally except where they would produce NaN for a derivative that exists:
//  1. Exponent p == 0: pow(a, 0) == 1 for every a (0 and NaN included), so the derivative is
//     exactly 0; the literal 0 * pow(0, -1) would be NaN at a == 0.
//  2. Base a == 0, integer p >= 1: handled by the literal formula, exactly: p * pow(0, p - 1) is
//     1 for p == 1 (pow(0, 0) == 1) and 0 for p >= 2. (Never rewrite it as p * pow(a, p) / a,
//     which is 0 / 0 there.) A negative base with an integer exponent is exact the same way.
//  3. Base a == 0, 0 < p < 1: the derivative is +inf (a vertical tangent, as for sqrt(0)); left
//     to the literal formula. Base a < 0 with non-integer p: value and derivative NaN (no real
//     power).
//  4. Constant base b == 0, exponent x > 0: 0^x == 0 for every x near the exponent, so the
//     derivative is exactly 0; the literal 0 * log(0) would be NaN. For b == 0 with x <= 0 (a
//     pole or a jump) and for b < 0 (no real power for non-integer x) there is no derivative, and
//     the literal formula gives inf or NaN.
//  5. pow(dual, dual) with a constant exponent (no dual part): computed as pow(dual, double), so
//     cases 1-3 apply and a negative base with a constant integer exponent does not pick up the
//     NaN of log(a) * 0.
//  6. pow(dual, dual) with a constant base: computed as pow(double, dual) (case 4).
//  7. pow(dual, dual) with both varying: the two partials, with case 1 (x == 0: the partial in a
//     is 0) and case 4 (a == 0, x > 0: the partial in x is 0).

template <int N>
SENS_HD inline Dual<N> pow(const Dual<N>& a, double p) {
  const double f = pow(a.v, p);
  if (p == 0.0) return Dual<N>(f);                    // case 1
  return detail::chain(a, f, p * pow(a.v, p - 1.0));  // cases 2 and 3
}

template <int N>
SENS_HD inline Dual<N> pow(double b, const Dual<N>& x) {
  const double f = pow(b, x.v);
  if (b == 0.0 && x.v > 0.0) return Dual<N>(f);  // case 4, derivative exists
  return detail::chain(x, f, f * log(b));
}

template <int N>
SENS_HD inline Dual<N> pow(const Dual<N>& a, const Dual<N>& x) {
  if (detail::is_constant(x)) return pow(a, x.v);  // case 5
  if (detail::is_constant(a)) return pow(a.v, x);  // case 6
  // case 7
  const double f = pow(a.v, x.v);
  const double fa = x.v == 0.0 ? 0.0 : x.v * pow(a.v, x.v - 1.0);
  const double fx = (a.v == 0.0 && x.v > 0.0) ? 0.0 : f * log(a.v);
  return detail::chain(a, x, f, fa, fx);
}

// ---- classification ------------------------------------------------------------------------

// True when the value and every derivative are finite.
template <int N>
SENS_HD inline bool isfinite(const Dual<N>& x) {
  bool ok = detail::is_finite(x.v);
  for (int j = 0; j < N; ++j) ok = ok && detail::is_finite(x.d[j]);
  return ok;
}

SENS_END_NAMESPACE
