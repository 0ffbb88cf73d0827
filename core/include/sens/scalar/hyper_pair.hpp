// sens: the four-part hyper-dual number of Fike and Alonso, as used in the seed paper
// (D'Onofrio, Sagliano, Arslantas, Eq. 23-32):
//
//   x = v + e1 eps1 + e2 eps2 + e12 eps1 eps2,   eps1^2 = eps2^2 = (eps1 eps2)^2 = 0.
//
// The Taylor series of f at such a number stops at the eps1 eps2 term (seed Eq. 29):
//
//   f(a + b eps1 + c eps2 + d eps1 eps2) = f(a) + f'(a) b eps1 + f'(a) c eps2
//                                          + (f'(a) d + f''(a) b c) eps1 eps2,
//
// so seeding x_j with eps1 and x_k with eps2 (the same variable with both for j == k) gives
// df/dx_j in e1, df/dx_k in e2 and d2f/dx_j dx_k in e12 (seed Eq. 30-32), exactly. One
// evaluation yields one Hessian entry; HyperDual<N> yields all of them at once.
//
// The comparisons and the elementary functions are those of derivative_scalar.hpp, shared with
// Dual and HyperDual: each function is given there by its Taylor coefficients (detail::taylor_*,
// each headed by its expansion), which HyperPair applies through its chain rule, the members
// chain() below; so all derivative types share one source of maths. As for Dual, the value part
// is bit-identical to the plain-double computation.
//
// Host, nvcc device code and NVRTC all compile this header.
#pragma once

#include "sens/scalar/hyper_dual.hpp"

SENS_BEGIN_NAMESPACE

struct HyperPair {
  static constexpr int order = 2;  // highest derivative order carried

  double v;    // value
  double e1;   // eps1 part: derivative along the first seed
  double e2;   // eps2 part: derivative along the second seed
  double e12;  // eps1 eps2 part: mixed second derivative

  SENS_HD constexpr HyperPair() : v(0.0), e1(0.0), e2(0.0), e12(0.0) {}

  // A constant. Explicit, as for Dual.
  SENS_HD constexpr explicit HyperPair(double value) : v(value), e1(0.0), e2(0.0), e12(0.0) {}

  // Assigning a plain double makes a constant (as for Dual).
  SENS_HD constexpr HyperPair& operator=(double value) {
    v = value;
    e1 = e2 = e12 = 0.0;
    return *this;
  }
  SENS_HD constexpr HyperPair(const HyperPair&) = default;
  SENS_HD constexpr HyperPair& operator=(const HyperPair&) = default;

  SENS_HD constexpr HyperPair(double value, double eps1, double eps2, double eps12)
      : v(value), e1(eps1), e2(eps2), e12(eps12) {}

  // An independent variable, seeded along eps1 and/or eps2 with unit step.
  SENS_HD static constexpr HyperPair variable(double value, bool in_e1, bool in_e2) {
    return HyperPair(value, in_e1 ? 1.0 : 0.0, in_e2 ? 1.0 : 0.0, 0.0);
  }

  SENS_HD constexpr HyperPair& operator+=(const HyperPair& b) {
    v += b.v;
    e1 += b.e1;
    e2 += b.e2;
    e12 += b.e12;
    return *this;
  }
  SENS_HD constexpr HyperPair& operator-=(const HyperPair& b) {
    v -= b.v;
    e1 -= b.e1;
    e2 -= b.e2;
    e12 -= b.e12;
    return *this;
  }
  SENS_HD constexpr HyperPair& operator*=(const HyperPair& b);
  SENS_HD constexpr HyperPair& operator/=(const HyperPair& b);

  SENS_HD constexpr HyperPair& operator+=(double s) {
    v += s;
    return *this;
  }
  SENS_HD constexpr HyperPair& operator-=(double s) {
    v -= s;
    return *this;
  }
  SENS_HD constexpr HyperPair& operator*=(double s);
  SENS_HD constexpr HyperPair& operator/=(double s);

  // The chain rules through which derivative_scalar.hpp's elementary functions act on a
  // HyperPair (defined below): f(*this) for a one-argument f with Taylor coefficients t, and
  // f(a, b) for a two-argument f with partials p.
  SENS_HD constexpr HyperPair chain(const detail::Taylor2& t) const;
  SENS_HD static constexpr HyperPair chain(const HyperPair& a, const HyperPair& b, const detail::Partials2& p);

  // True when only the value part is nonzero (a constant).
  SENS_HD constexpr bool is_constant() const { return e1 == 0.0 && e2 == 0.0 && e12 == 0.0; }
};

namespace detail {
template <>
struct IsDerivativeScalar<HyperPair> {
  static constexpr bool value = true;
};
}  // namespace detail

SENS_HD constexpr double value(const HyperPair& x) { return x.v; }

// f(a + b eps1 + c eps2 + d eps1 eps2) = f + f' b eps1 + f' c eps2 + (f' d + f'' b c) eps1 eps2
SENS_HD constexpr HyperPair HyperPair::chain(const detail::Taylor2& t) const {
  return HyperPair(t.f, t.d1 * e1, t.d1 * e2, t.d1 * e12 + t.d2 * e1 * e2);
}

// The two-argument version: e12 = fa a.e12 + fb b.e12 + faa a.e1 a.e2
//                                  + fab (a.e1 b.e2 + a.e2 b.e1) + fbb b.e1 b.e2.
SENS_HD constexpr HyperPair HyperPair::chain(const HyperPair& a, const HyperPair& b, const detail::Partials2& p) {
  // Grouped exactly as HyperDual's two-argument chain rule (same roundings).
  const double ca = p.faa * a.e1 + p.fab * b.e1;
  const double cb = p.fab * a.e1 + p.fbb * b.e1;
  return HyperPair(p.f, p.fa * a.e1 + p.fb * b.e1, p.fa * a.e2 + p.fb * b.e2,
                   p.fa * a.e12 + p.fb * b.e12 + ca * a.e2 + cb * b.e2);
}

// ---- arithmetic ----------------------------------------------------------------------------

SENS_HD constexpr HyperPair operator+(const HyperPair& a) { return a; }
SENS_HD constexpr HyperPair operator-(const HyperPair& a) { return HyperPair(-a.v, -a.e1, -a.e2, -a.e12); }

// Sums and differences act part by part.
SENS_HD constexpr HyperPair operator+(const HyperPair& a, const HyperPair& b) {
  return HyperPair(a.v + b.v, a.e1 + b.e1, a.e2 + b.e2, a.e12 + b.e12);
}
SENS_HD constexpr HyperPair operator+(const HyperPair& a, double s) { return HyperPair(a.v + s, a.e1, a.e2, a.e12); }
SENS_HD constexpr HyperPair operator+(double s, const HyperPair& b) { return HyperPair(s + b.v, b.e1, b.e2, b.e12); }
SENS_HD constexpr HyperPair operator-(const HyperPair& a, const HyperPair& b) {
  return HyperPair(a.v - b.v, a.e1 - b.e1, a.e2 - b.e2, a.e12 - b.e12);
}
SENS_HD constexpr HyperPair operator-(const HyperPair& a, double s) { return HyperPair(a.v - s, a.e1, a.e2, a.e12); }
SENS_HD constexpr HyperPair operator-(double s, const HyperPair& b) { return HyperPair(s - b.v, -b.e1, -b.e2, -b.e12); }

// (a + b1 eps1 + b2 eps2 + b12 eps1 eps2)(c + d1 eps1 + d2 eps2 + d12 eps1 eps2)
//   = a c + (a d1 + b1 c) eps1 + (a d2 + b2 c) eps2 + (a d12 + b1 d2 + b2 d1 + b12 c) eps1 eps2
SENS_HD constexpr HyperPair operator*(const HyperPair& a, const HyperPair& b) {
  // The eps1 eps2 part summed in HyperDual's order, so `hyperdual mode=pairs` and `mode=vector`
  // agree bit for bit.
  return HyperPair(a.v * b.v, a.v * b.e1 + a.e1 * b.v, a.v * b.e2 + a.e2 * b.v,
                   a.v * b.e12 + a.e12 * b.v + a.e1 * b.e2 + a.e2 * b.e1);
}
SENS_HD constexpr HyperPair operator*(const HyperPair& a, double s) {
  return HyperPair(a.v * s, a.e1 * s, a.e2 * s, a.e12 * s);
}
SENS_HD constexpr HyperPair operator*(double s, const HyperPair& b) {
  return HyperPair(s * b.v, s * b.e1, s * b.e2, s * b.e12);
}

// q = a / b solves q b = a; matching parts of the product:
//   q.e1 = (a.e1 - q.v b.e1) / b.v,  q.e2 likewise,
//   q.e12 = (a.e12 - q.v b.e12 - q.e1 b.e2 - q.e2 b.e1) / b.v.
SENS_HD constexpr HyperPair operator/(const HyperPair& a, const HyperPair& b) {
  const double q = a.v / b.v;
  const double inv = 1.0 / b.v;
  const double q1 = (a.e1 - q * b.e1) * inv;
  const double q2 = (a.e2 - q * b.e2) * inv;
  return HyperPair(q, q1, q2, (a.e12 - q * b.e12 - q1 * b.e2 - q2 * b.e1) * inv);
}
SENS_HD constexpr HyperPair operator/(const HyperPair& a, double s) {
  const double inv = 1.0 / s;
  return HyperPair(a.v / s, a.e1 * inv, a.e2 * inv, a.e12 * inv);
}
// q = s / b: the quotient rule with a.e1 = a.e2 = a.e12 = 0.
SENS_HD constexpr HyperPair operator/(double s, const HyperPair& b) {
  const double q = s / b.v;
  const double inv = 1.0 / b.v;
  const double c = -q / b.v;  // as Dual's s / b, so e1 and e2 agree with Dual bit for bit
  const double q1 = c * b.e1;
  const double q2 = c * b.e2;
  return HyperPair(q, q1, q2, -(q * b.e12 + q1 * b.e2 + q2 * b.e1) * inv);
}

SENS_HD constexpr HyperPair& HyperPair::operator*=(const HyperPair& b) { return *this = *this * b; }
SENS_HD constexpr HyperPair& HyperPair::operator/=(const HyperPair& b) { return *this = *this / b; }
SENS_HD constexpr HyperPair& HyperPair::operator*=(double s) { return *this = *this * s; }
SENS_HD constexpr HyperPair& HyperPair::operator/=(double s) { return *this = *this / s; }

// True when all four parts are finite.
SENS_HD inline bool isfinite(const HyperPair& x) {
  return detail::is_finite(x.v) && detail::is_finite(x.e1) && detail::is_finite(x.e2) && detail::is_finite(x.e12);
}

SENS_END_NAMESPACE
