// sens: vector hyper-dual numbers of width N, for an exact gradient and Hessian in one evaluation.
//
// A HyperDual<N> carries a truncated second-order Taylor expansion in N directions,
//
//   x = v + sum_j g[j] eps_j + sum_{j<=k} h_jk eps_j eps_k     (any product of three eps is 0),
//
// written so that g[j] = dx/dp_j and h_jk = d2x/dp_j dp_k: seeding p_j as v + 1 eps_j and running
// the program gives the full gradient and the full (symmetric) Hessian of the result at once. It
// is the N-direction generalisation of the four-part hyper-dual number of HyperPair (seed paper,
// Eq. 23-32), which yields one Hessian entry per evaluation.
//
// Storage: the Hessian's upper triangle (j <= k), packed row by row,
//
//   h[sym_index(j, k, N)],   sym_index(j, k, n) = j*n - j*(j-1)/2 + (k - j),
//
// so that row j starts right after the n - (j - 1) entries of row j - 1: for n = 3 the order is
// (0,0) (0,1) (0,2) (1,1) (1,2) (2,2).
//
// Rules. For one argument, with h the (non-real) part of the argument,
//   f(a + h) ~= f(a) + f'(a) h + f''(a) h^2/2,
// which on the components reads (detail::chain below)
//   v = f(a),  g_j = f'(a) a.g_j,  h_jk = f'(a) a.h_jk + f''(a) a.g_j a.g_k.
// So every one-argument function is given by its three Taylor coefficients (f, f', f''): the
// functions detail::taylor_* below compute them, each headed by its second-order expansion, and
// HyperPair (hyper_pair.hpp) uses the same coefficients. Two-argument functions (atan2, hypot,
// pow) are given by their value and five partials (detail::Partials2). Products:
//   h_jk(a b) = a.v b.h_jk + a.h_jk b.v + a.g_j b.g_k + a.g_k b.g_j.
//
// As for Dual, the value part of every result is the same floating-point operation as in the
// plain-double program, so the real part is bit-identical to the double computation.
//
// Host, nvcc device code and NVRTC all compile this header.
#pragma once

#include "sens/scalar/dual.hpp"

SENS_BEGIN_NAMESPACE

// Position of the Hessian entry (j, k) of an n-direction hyper-dual number in its packed upper
// triangle: j*n - j*(j-1)/2 + (k - j) for j <= k; (j, k) with j > k is the same entry as (k, j).
SENS_HD constexpr int sym_index(int j, int k, int n) {
  return j <= k ? j * n - j * (j - 1) / 2 + (k - j) : k * n - k * (k - 1) / 2 + (j - k);
}

template <int N>
struct HyperDual {
  static_assert(N >= 1, "a hyper-dual number needs at least one derivative direction");

  static constexpr int hess_size = N * (N + 1) / 2;

  double v;                   // value
  double g[N];                // gradient: g[j] = dx/dp_j
  double h[N * (N + 1) / 2];  // Hessian upper triangle, h[sym_index(j, k, N)] = d2x/dp_j dp_k

  SENS_HD constexpr HyperDual() : v(0.0), g{}, h{} {}

  // A constant: gradient and Hessian zero. Explicit, as for Dual.
  SENS_HD constexpr explicit HyperDual(double value) : v(value), g{}, h{} {}

  // Assigning a plain double makes a constant (as for Dual).
  SENS_HD constexpr HyperDual& operator=(double value) {
    v = value;
    for (int j = 0; j < N; ++j) g[j] = 0.0;
    for (int i = 0; i < hess_size; ++i) h[i] = 0.0;
    return *this;
  }
  SENS_HD constexpr HyperDual(const HyperDual&) = default;
  SENS_HD constexpr HyperDual& operator=(const HyperDual&) = default;

  // The independent variable number j: value `value`, g[j] = 1, Hessian zero.
  SENS_HD static constexpr HyperDual variable(double value, int j) {
    HyperDual r(value);
    r.g[j] = 1.0;
    return r;
  }

  // d2x/dp_j dp_k, either order.
  SENS_HD constexpr double hess(int j, int k) const { return h[sym_index(j, k, N)]; }

  SENS_HD constexpr HyperDual& operator+=(const HyperDual& b) {
    v += b.v;
    for (int j = 0; j < N; ++j) g[j] += b.g[j];
    for (int i = 0; i < hess_size; ++i) h[i] += b.h[i];
    return *this;
  }
  SENS_HD constexpr HyperDual& operator-=(const HyperDual& b) {
    v -= b.v;
    for (int j = 0; j < N; ++j) g[j] -= b.g[j];
    for (int i = 0; i < hess_size; ++i) h[i] -= b.h[i];
    return *this;
  }
  SENS_HD constexpr HyperDual& operator*=(const HyperDual& b) { return *this = *this * b; }
  SENS_HD constexpr HyperDual& operator/=(const HyperDual& b) { return *this = *this / b; }

  SENS_HD constexpr HyperDual& operator+=(double s) {
    v += s;
    return *this;
  }
  SENS_HD constexpr HyperDual& operator-=(double s) {
    v -= s;
    return *this;
  }
  SENS_HD constexpr HyperDual& operator*=(double s) { return *this = *this * s; }
  SENS_HD constexpr HyperDual& operator/=(double s) { return *this = *this / s; }
};

template <int N>
SENS_HD constexpr double value(const HyperDual<N>& x) {
  return x.v;
}

namespace detail {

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

// ---- second-order Taylor coefficients (shared by HyperDual and HyperPair) ----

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
// evaluated literally except where they would give NaN for a derivative that exists (the
// numbering continues Dual's list in dual.hpp):
//  1. Exponent p == 0: pow(a, 0) == 1 for every a, so f' = f'' = 0 exactly.
//  1b. Exponent p == 1: f'' = 0 exactly (the literal 0 * pow(0, -1) would be NaN at a == 0).
//  2. Base a == 0, integer p >= 2: the literal formulas are exact, since pow(0, 0) == 1: p == 2
//     gives f' = 0, f'' = 2; p >= 3 gives f' = f'' = 0. A negative base with an integer exponent
//     is exact the same way.
//  3. Base a == 0 with a non-integer p: f' or f'' is infinite (vertical tangent or infinite
//     curvature) and left to the literal formula; a < 0 with a non-integer p gives NaN.
//  4. Constant base b == 0, exponent x > 0: 0^x == 0 near x, so the x-derivatives are exactly 0
//     (the literal 0 * log(0) would be NaN). b == 0 with x <= 0 and b < 0 have no derivative in x.
//  5. pow(hd, hd) with a constant exponent: pow(hd, double) (cases 1-3).
//  6. pow(hd, hd) with a constant base: pow(double, hd) (case 4).
//  7. pow(hd, hd) with both varying: the partials, with cases 1/1b for the pure-base terms and,
//     at a == 0 with x > 0, case 4 for the pure-exponent terms; the mixed term
//     a^(x-1) (1 + x log(a)) is then 0 for x > 1 (its limit) and -inf for x <= 1.

// pow(a + h, p), p constant: cases 1, 1b, 2, 3.
SENS_HD inline Taylor2 taylor_pow_of_base(double a, double p) {
  const double f = pow(a, p);
  if (p == 0.0) return Taylor2{f, 0.0, 0.0};               // case 1
  const double d1 = p * pow(a, p - 1.0);                   // cases 2, 3
  if (p == 1.0) return Taylor2{f, d1, 0.0};                // case 1b
  return Taylor2{f, d1, p * (p - 1.0) * pow(a, p - 2.0)};  // cases 2, 3
}

// pow(b, x + k), b constant: case 4.
SENS_HD inline Taylor2 taylor_pow_of_exponent(double b, double x) {
  const double f = pow(b, x);
  if (b == 0.0 && x > 0.0) return Taylor2{f, 0.0, 0.0};  // case 4
  const double l = log(b);
  const double d1 = f * l;
  return Taylor2{f, d1, d1 * l};
}

// pow(a + h, x + k), both varying: case 7.
SENS_HD inline Partials2 partials_pow(double a, double x) {
  Partials2 p{};
  p.f = pow(a, x);
  const double pm1 = pow(a, x - 1.0);
  p.fa = x == 0.0 ? 0.0 : x * pm1;                                         // case 1
  p.faa = (x == 0.0 || x == 1.0) ? 0.0 : x * (x - 1.0) * pow(a, x - 2.0);  // cases 1, 1b
  if (a == 0.0 && x > 0.0) {                                               // case 4
    p.fb = 0.0;
    p.fbb = 0.0;
    p.fab = x > 1.0 ? 0.0 : pm1 * (1.0 + x * log(a));
  } else {
    const double l = log(a);
    p.fb = p.f * l;
    p.fbb = p.fb * l;
    p.fab = pm1 * (1.0 + x * l);
  }
  return p;
}

// ---- the chain rule on HyperDual ----

// f(a + h) ~= f(a) + f'(a) h + f''(a) h^2/2:
//   g_j = f' a.g_j,  h_jk = f' a.h_jk + f'' a.g_j a.g_k.
template <int N>
SENS_HD constexpr HyperDual<N> chain(const HyperDual<N>& a, const Taylor2& t) {
  HyperDual<N> r;
  r.v = t.f;
  for (int j = 0; j < N; ++j) r.g[j] = t.d1 * a.g[j];
  int row = 0;  // sym_index(j, j, N)
  for (int j = 0; j < N; ++j) {
    const double c = t.d2 * a.g[j];
    for (int k = j; k < N; ++k) r.h[row + k - j] = t.d1 * a.h[row + k - j] + c * a.g[k];
    row += N - j;
  }
  return r;
}

// f(a + h, b + k) ~= f + fa h + fb k + (faa h^2 + 2 fab h k + fbb k^2)/2:
//   g_j = fa a.g_j + fb b.g_j,
//   h_jk = fa a.h_jk + fb b.h_jk + faa a.g_j a.g_k + fab (a.g_j b.g_k + a.g_k b.g_j) + fbb b.g_j b.g_k.
template <int N>
SENS_HD constexpr HyperDual<N> chain(const HyperDual<N>& a, const HyperDual<N>& b, const Partials2& p) {
  HyperDual<N> r;
  r.v = p.f;
  for (int j = 0; j < N; ++j) r.g[j] = p.fa * a.g[j] + p.fb * b.g[j];
  int row = 0;
  for (int j = 0; j < N; ++j) {
    const double ca = p.faa * a.g[j] + p.fab * b.g[j];
    const double cb = p.fab * a.g[j] + p.fbb * b.g[j];
    for (int k = j; k < N; ++k) {
      const int i = row + k - j;
      r.h[i] = p.fa * a.h[i] + p.fb * b.h[i] + ca * a.g[k] + cb * b.g[k];
    }
    row += N - j;
  }
  return r;
}

// True when x has no gradient and no Hessian part (a constant).
template <int N>
SENS_HD constexpr bool is_constant(const HyperDual<N>& x) {
  for (int j = 0; j < N; ++j)
    if (x.g[j] != 0.0) return false;
  for (int i = 0; i < HyperDual<N>::hess_size; ++i)
    if (x.h[i] != 0.0) return false;
  return true;
}

}  // namespace detail

// ---- arithmetic ----------------------------------------------------------------------------

template <int N>
SENS_HD constexpr HyperDual<N> operator+(const HyperDual<N>& a) {
  return a;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator-(const HyperDual<N>& a) {
  HyperDual<N> r;
  r.v = -a.v;
  for (int j = 0; j < N; ++j) r.g[j] = -a.g[j];
  for (int i = 0; i < HyperDual<N>::hess_size; ++i) r.h[i] = -a.h[i];
  return r;
}

// (a + h) + (b + k) = (a + b) + (h + k), part by part.
template <int N>
SENS_HD constexpr HyperDual<N> operator+(const HyperDual<N>& a, const HyperDual<N>& b) {
  HyperDual<N> r;
  r.v = a.v + b.v;
  for (int j = 0; j < N; ++j) r.g[j] = a.g[j] + b.g[j];
  for (int i = 0; i < HyperDual<N>::hess_size; ++i) r.h[i] = a.h[i] + b.h[i];
  return r;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator+(const HyperDual<N>& a, double s) {
  HyperDual<N> r = a;
  r.v = a.v + s;
  return r;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator+(double s, const HyperDual<N>& b) {
  HyperDual<N> r = b;
  r.v = s + b.v;
  return r;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator-(const HyperDual<N>& a, const HyperDual<N>& b) {
  HyperDual<N> r;
  r.v = a.v - b.v;
  for (int j = 0; j < N; ++j) r.g[j] = a.g[j] - b.g[j];
  for (int i = 0; i < HyperDual<N>::hess_size; ++i) r.h[i] = a.h[i] - b.h[i];
  return r;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator-(const HyperDual<N>& a, double s) {
  HyperDual<N> r = a;
  r.v = a.v - s;
  return r;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator-(double s, const HyperDual<N>& b) {
  HyperDual<N> r = -b;
  r.v = s - b.v;
  return r;
}

// (a + h)(b + k) = a b + (a k + h b) + h k:
//   g_j = a.v b.g_j + a.g_j b.v,  h_jk = a.v b.h_jk + a.h_jk b.v + a.g_j b.g_k + a.g_k b.g_j.
template <int N>
SENS_HD constexpr HyperDual<N> operator*(const HyperDual<N>& a, const HyperDual<N>& b) {
  HyperDual<N> r;
  r.v = a.v * b.v;
  for (int j = 0; j < N; ++j) r.g[j] = a.v * b.g[j] + a.g[j] * b.v;
  int row = 0;
  for (int j = 0; j < N; ++j) {
    for (int k = j; k < N; ++k) {
      const int i = row + k - j;
      r.h[i] = a.v * b.h[i] + a.h[i] * b.v + a.g[j] * b.g[k] + a.g[k] * b.g[j];
    }
    row += N - j;
  }
  return r;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator*(const HyperDual<N>& a, double s) {
  HyperDual<N> r;
  r.v = a.v * s;
  for (int j = 0; j < N; ++j) r.g[j] = a.g[j] * s;
  for (int i = 0; i < HyperDual<N>::hess_size; ++i) r.h[i] = a.h[i] * s;
  return r;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator*(double s, const HyperDual<N>& b) {
  HyperDual<N> r;
  r.v = s * b.v;
  for (int j = 0; j < N; ++j) r.g[j] = s * b.g[j];
  for (int i = 0; i < HyperDual<N>::hess_size; ++i) r.h[i] = s * b.h[i];
  return r;
}

// q = a / b solves q b = a; matching the parts of the product rule:
//   q.g_j = (a.g_j - q.v b.g_j) / b.v,
//   q.h_jk = (a.h_jk - q.v b.h_jk - q.g_j b.g_k - q.g_k b.g_j) / b.v.
template <int N>
SENS_HD constexpr HyperDual<N> operator/(const HyperDual<N>& a, const HyperDual<N>& b) {
  HyperDual<N> q;
  q.v = a.v / b.v;
  const double inv = 1.0 / b.v;
  for (int j = 0; j < N; ++j) q.g[j] = (a.g[j] - q.v * b.g[j]) * inv;
  int row = 0;
  for (int j = 0; j < N; ++j) {
    for (int k = j; k < N; ++k) {
      const int i = row + k - j;
      q.h[i] = (a.h[i] - q.v * b.h[i] - q.g[j] * b.g[k] - q.g[k] * b.g[j]) * inv;
    }
    row += N - j;
  }
  return q;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator/(const HyperDual<N>& a, double s) {
  HyperDual<N> r;
  r.v = a.v / s;
  const double inv = 1.0 / s;
  for (int j = 0; j < N; ++j) r.g[j] = a.g[j] * inv;
  for (int i = 0; i < HyperDual<N>::hess_size; ++i) r.h[i] = a.h[i] * inv;
  return r;
}

// q = s / b: the quotient rule above with a.g = a.h = 0.
template <int N>
SENS_HD constexpr HyperDual<N> operator/(double s, const HyperDual<N>& b) {
  HyperDual<N> q;
  q.v = s / b.v;
  const double inv = 1.0 / b.v;
  const double c = -q.v / b.v;  // the same operations as Dual's s / b, so the gradients agree bit for bit
  for (int j = 0; j < N; ++j) q.g[j] = c * b.g[j];
  int row = 0;
  for (int j = 0; j < N; ++j) {
    for (int k = j; k < N; ++k) {
      const int i = row + k - j;
      q.h[i] = -(q.v * b.h[i] + q.g[j] * b.g[k] + q.g[k] * b.g[j]) * inv;
    }
    row += N - j;
  }
  return q;
}

// ---- comparisons: on the value part only ---------------------------------------------------

template <int N>
SENS_HD constexpr bool operator<(const HyperDual<N>& a, const HyperDual<N>& b) {
  return a.v < b.v;
}
template <int N>
SENS_HD constexpr bool operator>(const HyperDual<N>& a, const HyperDual<N>& b) {
  return a.v > b.v;
}
template <int N>
SENS_HD constexpr bool operator<=(const HyperDual<N>& a, const HyperDual<N>& b) {
  return a.v <= b.v;
}
template <int N>
SENS_HD constexpr bool operator>=(const HyperDual<N>& a, const HyperDual<N>& b) {
  return a.v >= b.v;
}
template <int N>
SENS_HD constexpr bool operator==(const HyperDual<N>& a, const HyperDual<N>& b) {
  return a.v == b.v;
}
template <int N>
SENS_HD constexpr bool operator!=(const HyperDual<N>& a, const HyperDual<N>& b) {
  return a.v != b.v;
}

template <int N>
SENS_HD constexpr bool operator<(const HyperDual<N>& a, double s) {
  return a.v < s;
}
template <int N>
SENS_HD constexpr bool operator>(const HyperDual<N>& a, double s) {
  return a.v > s;
}
template <int N>
SENS_HD constexpr bool operator<=(const HyperDual<N>& a, double s) {
  return a.v <= s;
}
template <int N>
SENS_HD constexpr bool operator>=(const HyperDual<N>& a, double s) {
  return a.v >= s;
}
template <int N>
SENS_HD constexpr bool operator==(const HyperDual<N>& a, double s) {
  return a.v == s;
}
template <int N>
SENS_HD constexpr bool operator!=(const HyperDual<N>& a, double s) {
  return a.v != s;
}

template <int N>
SENS_HD constexpr bool operator<(double s, const HyperDual<N>& b) {
  return s < b.v;
}
template <int N>
SENS_HD constexpr bool operator>(double s, const HyperDual<N>& b) {
  return s > b.v;
}
template <int N>
SENS_HD constexpr bool operator<=(double s, const HyperDual<N>& b) {
  return s <= b.v;
}
template <int N>
SENS_HD constexpr bool operator>=(double s, const HyperDual<N>& b) {
  return s >= b.v;
}
template <int N>
SENS_HD constexpr bool operator==(double s, const HyperDual<N>& b) {
  return s == b.v;
}
template <int N>
SENS_HD constexpr bool operator!=(double s, const HyperDual<N>& b) {
  return s != b.v;
}

// ---- elementary functions: the chain rule on the coefficients of detail::taylor_* -----------

template <int N>
SENS_HD inline HyperDual<N> sqrt(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_sqrt(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> cbrt(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_cbrt(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> exp(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_exp(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> log(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_log(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> sin(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_sin(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> cos(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_cos(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> tan(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_tan(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> asin(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_asin(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> acos(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_acos(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> atan(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_atan(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> sinh(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_sinh(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> cosh(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_cosh(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> tanh(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_tanh(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> abs(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_abs(a.v));
}
template <int N>
SENS_HD inline HyperDual<N> fabs(const HyperDual<N>& a) {
  return detail::chain(a, detail::taylor_abs(a.v));
}

template <int N>
SENS_HD inline HyperDual<N> atan2(const HyperDual<N>& y, const HyperDual<N>& x) {
  return detail::chain(y, x, detail::partials_atan2(y.v, x.v));
}
template <int N>
SENS_HD inline HyperDual<N> atan2(const HyperDual<N>& y, double x) {
  return detail::chain(y, detail::in_first(detail::partials_atan2(y.v, x)));
}
template <int N>
SENS_HD inline HyperDual<N> atan2(double y, const HyperDual<N>& x) {
  return detail::chain(x, detail::in_second(detail::partials_atan2(y, x.v)));
}

template <int N>
SENS_HD inline HyperDual<N> hypot(const HyperDual<N>& a, const HyperDual<N>& b) {
  return detail::chain(a, b, detail::partials_hypot(a.v, b.v));
}
template <int N>
SENS_HD inline HyperDual<N> hypot(const HyperDual<N>& a, double b) {
  return detail::chain(a, detail::in_first(detail::partials_hypot(a.v, b)));
}
template <int N>
SENS_HD inline HyperDual<N> hypot(double a, const HyperDual<N>& b) {
  return detail::chain(b, detail::in_second(detail::partials_hypot(a, b.v)));
}

// pow: the cases are listed above detail::taylor_pow_of_base.
template <int N>
SENS_HD inline HyperDual<N> pow(const HyperDual<N>& a, double p) {
  return detail::chain(a, detail::taylor_pow_of_base(a.v, p));
}
template <int N>
SENS_HD inline HyperDual<N> pow(double b, const HyperDual<N>& x) {
  return detail::chain(x, detail::taylor_pow_of_exponent(b, x.v));
}
template <int N>
SENS_HD inline HyperDual<N> pow(const HyperDual<N>& a, const HyperDual<N>& x) {
  if (detail::is_constant(x)) return pow(a, x.v);              // case 5
  if (detail::is_constant(a)) return pow(a.v, x);              // case 6
  return detail::chain(a, x, detail::partials_pow(a.v, x.v));  // case 7
}

// True when the value, the gradient and the Hessian are all finite.
template <int N>
SENS_HD inline bool isfinite(const HyperDual<N>& x) {
  bool ok = detail::is_finite(x.v);
  for (int j = 0; j < N; ++j) ok = ok && detail::is_finite(x.g[j]);
  for (int i = 0; i < HyperDual<N>::hess_size; ++i) ok = ok && detail::is_finite(x.h[i]);
  return ok;
}

SENS_END_NAMESPACE
