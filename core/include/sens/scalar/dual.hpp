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
// Each arithmetic rule below is one small function headed by its first-order expansion, h
// standing for the dual part of the argument; the comparisons and the elementary functions (sqrt,
// sin, pow, ...) are shared with HyperDual and HyperPair in derivative_scalar.hpp, which this
// type serves through its chain rule, the members chain(). The value part of every result is the
// very same floating-point operation that the plain-double program performs (a.v * b.v,
// sqrt(a.v), ...), so the real part of a dual computation is bit-identical to the double
// computation; derivative arithmetic may be arranged freely. (Bit identity also needs the compiler to contract both
// programs into FMAs the same way: build without FMA contraction, e.g. -ffp-contract=off, when the target has FMA.)
//
// The component loops are unrolled at compile time (SENS_UNROLL; config.hpp says why).
//
// Host, nvcc device code and NVRTC all compile this header: no standard header under NVRTC, every
// function SENS_HD, no heap, no exceptions, no virtuals.
#pragma once

#include "sens/scalar/derivative_scalar.hpp"

SENS_BEGIN_NAMESPACE

template <int N>
struct Dual {
  static_assert(N >= 1, "a dual number needs at least one derivative direction");

  static constexpr int order = 1;  // highest derivative order carried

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
    SENS_UNROLL for (int j = 0; j < N; ++j) d[j] = 0.0;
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
    SENS_UNROLL for (int j = 0; j < N; ++j) d[j] += b.d[j];
    return *this;
  }
  SENS_HD constexpr Dual& operator-=(const Dual& b) {
    v -= b.v;
    SENS_UNROLL for (int j = 0; j < N; ++j) d[j] -= b.d[j];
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

  // The chain rules through which derivative_scalar.hpp's elementary functions act on a Dual:
  // f(*this) for a one-argument f with Taylor coefficients t, and f(a, b) for a two-argument f
  // with partials p.
  SENS_HD constexpr Dual chain(const detail::Taylor2& t) const;
  SENS_HD static constexpr Dual chain(const Dual& a, const Dual& b, const detail::Partials2& p);

  // True when there is no dual part (a constant).
  SENS_HD constexpr bool is_constant() const;
};

namespace detail {
template <int N>
struct IsDerivativeScalar<Dual<N>> {
  static constexpr bool value = true;
};
}  // namespace detail

template <int N>
SENS_HD constexpr double value(const Dual<N>& x) {
  return x.v;
}

// The chain rule for a one-argument function: f(a + h) ~= f(a) + f'(a) h (no h^2 term: t.d2 is
// not used).
template <int N>
SENS_HD constexpr Dual<N> Dual<N>::chain(const detail::Taylor2& t) const {
  Dual r;
  r.v = t.f;
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = t.d1 * d[j];
  return r;
}

// The chain rule for a two-argument function: f(a + h, b + k) ~= f(a, b) + f_a h + f_b k.
template <int N>
SENS_HD constexpr Dual<N> Dual<N>::chain(const Dual& a, const Dual& b, const detail::Partials2& p) {
  Dual r;
  r.v = p.f;
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = p.fa * a.d[j] + p.fb * b.d[j];
  return r;
}

template <int N>
SENS_HD constexpr bool Dual<N>::is_constant() const {
  SENS_UNROLL for (int j = 0; j < N; ++j) {
    if (d[j] != 0.0) return false;
  }
  return true;
}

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
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = -a.d[j];
  return r;
}

// (a + h) + (b + k) = (a + b) + (h + k)
template <int N>
SENS_HD constexpr Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r;
  r.v = a.v + b.v;
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = a.d[j] + b.d[j];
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
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = a.d[j] - b.d[j];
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
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = -b.d[j];
  return r;
}

// (a + h) (b + k) = a b + (a k + h b)          (the h k term vanishes)
template <int N>
SENS_HD constexpr Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r;
  r.v = a.v * b.v;
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = a.v * b.d[j] + a.d[j] * b.v;
  return r;
}

// (a + h) s = a s + h s
template <int N>
SENS_HD constexpr Dual<N> operator*(const Dual<N>& a, double s) {
  Dual<N> r;
  r.v = a.v * s;
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = a.d[j] * s;
  return r;
}

// s (b + k) = s b + s k
template <int N>
SENS_HD constexpr Dual<N> operator*(double s, const Dual<N>& b) {
  Dual<N> r;
  r.v = s * b.v;
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = s * b.d[j];
  return r;
}

// (a + h) / (b + k) ~= a / b + (h - (a / b) k) / b
template <int N>
SENS_HD constexpr Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r;
  r.v = a.v / b.v;
  const double inv = 1.0 / b.v;
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = (a.d[j] - r.v * b.d[j]) * inv;
  return r;
}

// (a + h) / s = a / s + h / s
template <int N>
SENS_HD constexpr Dual<N> operator/(const Dual<N>& a, double s) {
  Dual<N> r;
  r.v = a.v / s;
  const double inv = 1.0 / s;
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = a.d[j] * inv;
  return r;
}

// s / (b + k) ~= s / b - (s / b) k / b
template <int N>
SENS_HD constexpr Dual<N> operator/(double s, const Dual<N>& b) {
  Dual<N> r;
  r.v = s / b.v;
  const double c = -r.v / b.v;
  SENS_UNROLL for (int j = 0; j < N; ++j) r.d[j] = c * b.d[j];
  return r;
}

// ---- classification ------------------------------------------------------------------------

// True when the value and every derivative are finite.
template <int N>
SENS_HD inline bool isfinite(const Dual<N>& x) {
  bool ok = detail::is_finite(x.v);
  SENS_UNROLL for (int j = 0; j < N; ++j) ok = ok && detail::is_finite(x.d[j]);
  return ok;
}

SENS_END_NAMESPACE
