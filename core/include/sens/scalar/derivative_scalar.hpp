// sens: what the derivative scalars Dual<N>, HyperDual<N> and HyperPair share, written once: the
// comparisons (on the value part) and the elementary functions.
//
// A one-argument function f enters every derivative scalar through its Taylor coefficients at
// the value a of the argument,
//
//   f(a + h) ~= f(a) + f'(a) h + f''(a) h^2/2,
//
// with h the scalar's non-real part. The functions detail::taylor_* below compute (f, f', f'')
// (a detail::Taylor2), each headed by its second-order expansion, and each scalar applies them
// with its own chain rule, the member x.chain(t): Dual<N> uses f and f' (its h^2 vanishes),
// HyperDual<N> and HyperPair all three. A two-argument function (atan2, hypot, pow) is given by
// its value and its five partials up to second order (detail::Partials2), applied by the static
// member S::chain(a, b, p). Because every scalar takes f(a) and f'(a) from the very same
// expressions, the value parts and first derivatives of the three agree bit for bit; and the
// value part is always the plain-double function of the value (sqrt(a.v), ...), so a scalar's
// real part is bit-identical to the double computation.
//
// The templates below are declared for the scalar types S that set detail::IsDerivativeScalar<S>
// (dual.hpp, hyper_dual.hpp and hyper_pair.hpp do, next to each type). Such an S has a value part
// v, a constant constructor S(double), the members chain(t), S::chain(a, b, p) and
// is_constant(), and S::order, the highest derivative order it carries.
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

// True for the derivative scalars (specialised next to each type); the templates below exist only
// for them. (No <type_traits> under NVRTC, hence the small enable-if.)
template <class S>
struct IsDerivativeScalar {
  static constexpr bool value = false;
};

template <bool B>
struct EnableIf {};
template <>
struct EnableIf<true> {
  using type = int;
};

template <class S>
using IfDerivativeScalar = typename EnableIf<IsDerivativeScalar<S>::value>::type;

// Second-order Taylor coefficients of a one-argument function at a point: f, f' and f''.
struct Taylor2 {
  double f, d1, d2;
};

// Value and partials up to second order of a two-argument function f(a, b).
struct Partials2 {
  double f, fa, fb, faa, fab, fbb;
};

// The coefficients of f(a, b) as a function of a alone (b constant) or of b alone.
SENS_HD constexpr Taylor2 in_first(const Partials2& p) { return Taylor2{p.f, p.fa, p.faa}; }
SENS_HD constexpr Taylor2 in_second(const Partials2& p) { return Taylor2{p.f, p.fb, p.fbb}; }

// ---- second-order Taylor coefficients ------------------------------------------------------

// sqrt(a + h) ~= sqrt(a) + h / (2 sqrt(a)) - h^2 / (8 a sqrt(a))
SENS_HD inline Taylor2 taylor_sqrt(double a) {
  const double s = sqrt(a);
  const double d1 = 0.5 / s;
  return Taylor2{s, d1, -0.5 * d1 / a};
}

// cbrt(a + h) ~= cbrt(a) + h / (3 cbrt(a)^2) - h^2 / (9 a cbrt(a)^2)
SENS_HD inline Taylor2 taylor_cbrt(double a) {
  const double c = cbrt(a);
  const double d1 = 1.0 / (3.0 * c * c);
  return Taylor2{c, d1, (-2.0 / 3.0) * d1 / a};
}

// exp(a + h) ~= exp(a) (1 + h + h^2/2)
SENS_HD inline Taylor2 taylor_exp(double a) {
  const double e = exp(a);
  return Taylor2{e, e, e};
}

// log(a + h) ~= log(a) + h / a - h^2 / (2 a^2)
SENS_HD inline Taylor2 taylor_log(double a) {
  const double d1 = 1.0 / a;
  return Taylor2{log(a), d1, -d1 * d1};
}

// sin(a + h) ~= sin(a) + cos(a) h - sin(a) h^2/2
SENS_HD inline Taylor2 taylor_sin(double a) {
  const double s = sin(a);
  return Taylor2{s, cos(a), -s};
}

// cos(a + h) ~= cos(a) - sin(a) h - cos(a) h^2/2
SENS_HD inline Taylor2 taylor_cos(double a) {
  const double c = cos(a);
  return Taylor2{c, -sin(a), -c};
}

// tan(a + h) ~= tan(a) + (1 + tan(a)^2) h + tan(a) (1 + tan(a)^2) h^2
SENS_HD inline Taylor2 taylor_tan(double a) {
  const double t = tan(a);
  const double d1 = 1.0 + t * t;
  return Taylor2{t, d1, 2.0 * t * d1};
}

// asin(a + h) ~= asin(a) + h / sqrt(1 - a^2) + a h^2 / (2 (1 - a^2)^(3/2))
SENS_HD inline Taylor2 taylor_asin(double a) {
  const double r = 1.0 / sqrt(1.0 - a * a);
  return Taylor2{asin(a), r, a * r * r * r};
}

// acos(a + h) ~= acos(a) - h / sqrt(1 - a^2) - a h^2 / (2 (1 - a^2)^(3/2))
SENS_HD inline Taylor2 taylor_acos(double a) {
  const double r = 1.0 / sqrt(1.0 - a * a);
  return Taylor2{acos(a), -r, -a * r * r * r};
}

// atan(a + h) ~= atan(a) + h / (1 + a^2) - a h^2 / (1 + a^2)^2
SENS_HD inline Taylor2 taylor_atan(double a) {
  const double r = 1.0 / (1.0 + a * a);
  return Taylor2{atan(a), r, -2.0 * a * r * r};
}

// sinh(a + h) ~= sinh(a) + cosh(a) h + sinh(a) h^2/2
SENS_HD inline Taylor2 taylor_sinh(double a) {
  const double s = sinh(a);
  return Taylor2{s, cosh(a), s};
}

// cosh(a + h) ~= cosh(a) + sinh(a) h + cosh(a) h^2/2
SENS_HD inline Taylor2 taylor_cosh(double a) {
  const double c = cosh(a);
  return Taylor2{c, sinh(a), c};
}

// tanh(a + h) ~= tanh(a) + (1 - tanh(a)^2) h - tanh(a) (1 - tanh(a)^2) h^2
SENS_HD inline Taylor2 taylor_tanh(double a) {
  const double t = tanh(a);
  const double d1 = 1.0 - t * t;
  return Taylor2{t, d1, -2.0 * t * d1};
}

// |a + h| ~= |a| + sign(a) h  (+ 0 h^2), taking sign(0) = +1 (the right derivative).
SENS_HD inline Taylor2 taylor_abs(double a) { return Taylor2{fabs(a), a < 0.0 ? -1.0 : 1.0, 0.0}; }

// atan2(a + h, b + k) ~= atan2(a, b) + (b h - a k) / r^2
//                        + (-a b h^2 + (a^2 - b^2) h k + a b k^2) / r^4,    r^2 = a^2 + b^2
// (a is the y argument, b the x argument).
SENS_HD inline Partials2 partials_atan2(double a, double b) {
  const double inv = 1.0 / (a * a + b * b);
  const double inv2 = inv * inv;
  const double ab2 = 2.0 * a * b * inv2;
  return Partials2{atan2(a, b), b * inv, -a * inv, -ab2, (a * a - b * b) * inv2, ab2};
}

// hypot(a + h, b + k) ~= r + (a h + b k) / r + (b h - a k)^2 / (2 r^3),    r = hypot(a, b)
SENS_HD inline Partials2 partials_hypot(double a, double b) {
  const double r = hypot(a, b);
  const double inv = 1.0 / r;
  const double fa = a * inv;
  const double fb = b * inv;
  return Partials2{r, fa, fb, fb * fb * inv, -fa * fb * inv, fa * fa * inv};
}

// ---- pow ----
//
// pow(a + h, p) ~= a^p + p a^(p-1) h + p (p-1) a^(p-2) h^2/2                 (exponent constant)
// pow(b, x + k) ~= b^x + b^x log(b) k + b^x log(b)^2 k^2/2                   (base constant)
// pow(a + h, x + k) ~= a^x + x a^(x-1) h + a^x log(a) k
//                      + x (x-1) a^(x-2) h^2/2 + a^(x-1) (1 + x log(a)) h k + a^x log(a)^2 k^2/2
//
// The value part is always pow(a, x) of the plain-double program. The derivative formulas are
// evaluated literally except where they would give NaN for a derivative that exists:
//  1. Exponent p == 0: pow(a, 0) == 1 for every a (0 and NaN included), so the result is a
//     constant; the literal 0 * pow(0, -1) would be NaN at a == 0.
//  1b. Exponent p == 1: f'' = 0 exactly (the literal 0 * pow(0, -1) would be NaN at a == 0).
//  2. Base a == 0, integer p >= 1: the literal formulas are exact, since pow(0, 0) == 1: p == 1
//     gives f' = 1, p == 2 gives f' = 0, f'' = 2, p >= 3 gives f' = f'' = 0. (Never rewrite
//     p pow(a, p - 1) as p pow(a, p) / a, which is 0 / 0 there.) A negative base with an integer
//     exponent is exact the same way.
//  3. Base a == 0 with a non-integer p: f' or f'' is infinite (a vertical tangent, as for
//     sqrt(0), or infinite curvature) and left to the literal formula; a < 0 with a non-integer p
//     gives NaN (no real power).
//  4. Constant base b == 0, exponent x > 0: 0^x == 0 for every x near the exponent, so the result
//     is a constant; the literal 0 * log(0) would be NaN. For b == 0 with x <= 0 (a pole or a
//     jump) and for b < 0 (no real power for non-integer x) there is no derivative, and the
//     literal formula gives inf or NaN.
//  5. pow(s, s) with a constant exponent (no derivative part): computed as pow(s, double), so
//     cases 1-3 apply and a negative base with a constant integer exponent does not pick up the
//     NaN of log(a) * 0.
//  6. pow(s, s) with a constant base: computed as pow(double, s) (case 4).
//  7. pow(s, s) with both varying: the partials, with cases 1/1b for the pure-base terms and, at
//     a == 0 with x > 0, case 4 for the pure-exponent terms; the mixed term a^(x-1) (1 + x log(a))
//     is then 0 for x > 1 (its limit) and -inf for x <= 1.
// The coefficients are computed up to the order Order the scalar carries: for Dual (Order 1) the
// second-order terms would cost one more pow() or log() call for nothing.

// pow(a + h, p), p constant and nonzero: cases 1b, 2, 3.
template <int Order>
SENS_HD inline Taylor2 taylor_pow_of_base(double a, double p) {
  const double f = pow(a, p);
  const double d1 = p * pow(a, p - 1.0);
  if (Order < 2 || p == 1.0) return Taylor2{f, d1, 0.0};  // case 1b
  return Taylor2{f, d1, p * (p - 1.0) * pow(a, p - 2.0)};
}

// pow(b, x + k), b constant, with the derivatives of case 4 excluded: f' = b^x log(b).
SENS_HD inline Taylor2 taylor_pow_of_exponent(double b, double x) {
  const double f = pow(b, x);
  const double l = log(b);
  const double d1 = f * l;
  return Taylor2{f, d1, d1 * l};
}

// pow(a + h, x + k), both varying: case 7.
template <int Order>
SENS_HD inline Partials2 partials_pow(double a, double x) {
  Partials2 p{};
  p.f = pow(a, x);
  const double pm1 = pow(a, x - 1.0);
  p.fa = x == 0.0 ? 0.0 : x * pm1;                                                         // case 1
  if (Order >= 2) p.faa = (x == 0.0 || x == 1.0) ? 0.0 : x * (x - 1.0) * pow(a, x - 2.0);  // cases 1, 1b
  if (a == 0.0 && x > 0.0) {                                                               // case 4
    p.fb = 0.0;
    p.fbb = 0.0;
    if (Order >= 2) p.fab = x > 1.0 ? 0.0 : pm1 * (1.0 + x * log(a));
  } else {
    const double l = log(a);
    p.fb = p.f * l;
    p.fbb = p.fb * l;
    p.fab = pm1 * (1.0 + x * l);
  }
  return p;
}

}  // namespace detail

// ---- comparisons: on the value part only ---------------------------------------------------

template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator<(const S& a, const S& b) {
  return a.v < b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator>(const S& a, const S& b) {
  return a.v > b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator<=(const S& a, const S& b) {
  return a.v <= b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator>=(const S& a, const S& b) {
  return a.v >= b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator==(const S& a, const S& b) {
  return a.v == b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator!=(const S& a, const S& b) {
  return a.v != b.v;
}

template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator<(const S& a, double s) {
  return a.v < s;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator>(const S& a, double s) {
  return a.v > s;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator<=(const S& a, double s) {
  return a.v <= s;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator>=(const S& a, double s) {
  return a.v >= s;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator==(const S& a, double s) {
  return a.v == s;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator!=(const S& a, double s) {
  return a.v != s;
}

template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator<(double s, const S& b) {
  return s < b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator>(double s, const S& b) {
  return s > b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator<=(double s, const S& b) {
  return s <= b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator>=(double s, const S& b) {
  return s >= b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator==(double s, const S& b) {
  return s == b.v;
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD constexpr bool operator!=(double s, const S& b) {
  return s != b.v;
}

// ---- elementary functions: the chain rule on the coefficients of detail::taylor_* -----------

template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S sqrt(const S& a) {
  return a.chain(detail::taylor_sqrt(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S cbrt(const S& a) {
  return a.chain(detail::taylor_cbrt(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S exp(const S& a) {
  return a.chain(detail::taylor_exp(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S log(const S& a) {
  return a.chain(detail::taylor_log(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S sin(const S& a) {
  return a.chain(detail::taylor_sin(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S cos(const S& a) {
  return a.chain(detail::taylor_cos(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S tan(const S& a) {
  return a.chain(detail::taylor_tan(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S asin(const S& a) {
  return a.chain(detail::taylor_asin(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S acos(const S& a) {
  return a.chain(detail::taylor_acos(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S atan(const S& a) {
  return a.chain(detail::taylor_atan(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S sinh(const S& a) {
  return a.chain(detail::taylor_sinh(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S cosh(const S& a) {
  return a.chain(detail::taylor_cosh(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S tanh(const S& a) {
  return a.chain(detail::taylor_tanh(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S abs(const S& a) {
  return a.chain(detail::taylor_abs(a.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S fabs(const S& a) {
  return a.chain(detail::taylor_abs(a.v));
}

template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S atan2(const S& y, const S& x) {
  return S::chain(y, x, detail::partials_atan2(y.v, x.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S atan2(const S& y, double x) {
  return y.chain(detail::in_first(detail::partials_atan2(y.v, x)));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S atan2(double y, const S& x) {
  return x.chain(detail::in_second(detail::partials_atan2(y, x.v)));
}

template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S hypot(const S& a, const S& b) {
  return S::chain(a, b, detail::partials_hypot(a.v, b.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S hypot(const S& a, double b) {
  return a.chain(detail::in_first(detail::partials_hypot(a.v, b)));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S hypot(double a, const S& b) {
  return b.chain(detail::in_second(detail::partials_hypot(a, b.v)));
}

// pow: the cases are listed above detail::taylor_pow_of_base.
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S pow(const S& a, double p) {
  if (p == 0.0) return S(pow(a.v, p));                           // case 1
  return a.chain(detail::taylor_pow_of_base<S::order>(a.v, p));  // cases 1b, 2, 3
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S pow(double b, const S& x) {
  if (b == 0.0 && x.v > 0.0) return S(pow(b, x.v));  // case 4
  return x.chain(detail::taylor_pow_of_exponent(b, x.v));
}
template <class S, detail::IfDerivativeScalar<S> = 0>
SENS_HD inline S pow(const S& a, const S& x) {
  if (x.is_constant()) return pow(a, x.v);                          // case 5
  if (a.is_constant()) return pow(a.v, x);                          // case 6
  return S::chain(a, x, detail::partials_pow<S::order>(a.v, x.v));  // case 7
}

SENS_END_NAMESPACE
