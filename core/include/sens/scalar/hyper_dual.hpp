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
// Loops. The loops over the rows j (not in the one-argument chain rule, where it gained nothing)
// and over the gradient are unrolled (SENS_UNROLL); the loop along a row (k = j .. N-1) is not.
// Each row is then a vector loop of the constant length N - j, without run-time trip counts
// (rolled, 30 % of the instructions of a HyperDual<6> rhs were that integer bookkeeping); unrolled
// as well, the rows become scalar code. The operations and their order are the same, so the bits.
//
// Rules. For one argument, with h the (non-real) part of the argument,
//   f(a + h) ~= f(a) + f'(a) h + f''(a) h^2/2,
// which on the components reads (the member chain(t) below)
//   v = f(a),  g_j = f'(a) a.g_j,  h_jk = f'(a) a.h_jk + f''(a) a.g_j a.g_k.
// So every one-argument function is given by its three Taylor coefficients (f, f', f''): the
// elementary functions and their coefficients (detail::taylor_*, each headed by its second-order
// expansion) are written once for Dual, HyperDual and HyperPair in derivative_scalar.hpp, as are
// the comparisons. Two-argument functions (atan2, hypot, pow) are given by their value and five
// partials (detail::Partials2). Products:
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
  static constexpr int order = 2;  // highest derivative order carried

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

  // The chain rules through which derivative_scalar.hpp's elementary functions act on a
  // HyperDual (defined below): f(*this) for a one-argument f with Taylor coefficients t, and
  // f(a, b) for a two-argument f with partials p.
  SENS_HD constexpr HyperDual chain(const detail::Taylor2& t) const;
  SENS_HD static constexpr HyperDual chain(const HyperDual& a, const HyperDual& b, const detail::Partials2& p);

  // True when there is no gradient and no Hessian part (a constant).
  SENS_HD constexpr bool is_constant() const;
};

namespace detail {
template <int N>
struct IsDerivativeScalar<HyperDual<N>> {
  static constexpr bool value = true;
};
}  // namespace detail

template <int N>
SENS_HD constexpr double value(const HyperDual<N>& x) {
  return x.v;
}

// ---- the chain rule on HyperDual ----

// f(a + h) ~= f(a) + f'(a) h + f''(a) h^2/2:
//   g_j = f' a.g_j,  h_jk = f' a.h_jk + f'' a.g_j a.g_k.
template <int N>
SENS_HD constexpr HyperDual<N> HyperDual<N>::chain(const detail::Taylor2& t) const {
  HyperDual r;
  r.v = t.f;
  SENS_UNROLL
  for (int j = 0; j < N; ++j) r.g[j] = t.d1 * g[j];
  int row = 0;  // sym_index(j, j, N)
  for (int j = 0; j < N; ++j) {
    const double c = t.d2 * g[j];
    for (int k = j; k < N; ++k) r.h[row + k - j] = t.d1 * h[row + k - j] + c * g[k];
    row += N - j;
  }
  return r;
}

// f(a + h, b + k) ~= f + fa h + fb k + (faa h^2 + 2 fab h k + fbb k^2)/2:
//   g_j = fa a.g_j + fb b.g_j,
//   h_jk = fa a.h_jk + fb b.h_jk + faa a.g_j a.g_k + fab (a.g_j b.g_k + a.g_k b.g_j) + fbb b.g_j b.g_k.
template <int N>
SENS_HD constexpr HyperDual<N> HyperDual<N>::chain(const HyperDual& a, const HyperDual& b, const detail::Partials2& p) {
  HyperDual r;
  r.v = p.f;
  SENS_UNROLL
  for (int j = 0; j < N; ++j) r.g[j] = p.fa * a.g[j] + p.fb * b.g[j];
  int row = 0;
  SENS_UNROLL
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

template <int N>
SENS_HD constexpr bool HyperDual<N>::is_constant() const {
  for (int j = 0; j < N; ++j)
    if (g[j] != 0.0) return false;
  for (int i = 0; i < hess_size; ++i)
    if (h[i] != 0.0) return false;
  return true;
}

// ---- arithmetic ----------------------------------------------------------------------------

template <int N>
SENS_HD constexpr HyperDual<N> operator+(const HyperDual<N>& a) {
  return a;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator-(const HyperDual<N>& a) {
  HyperDual<N> r;
  r.v = -a.v;
  SENS_UNROLL
  for (int j = 0; j < N; ++j) r.g[j] = -a.g[j];
  for (int i = 0; i < HyperDual<N>::hess_size; ++i) r.h[i] = -a.h[i];
  return r;
}

// (a + h) + (b + k) = (a + b) + (h + k), part by part.
template <int N>
SENS_HD constexpr HyperDual<N> operator+(const HyperDual<N>& a, const HyperDual<N>& b) {
  HyperDual<N> r;
  r.v = a.v + b.v;
  SENS_UNROLL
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
  SENS_UNROLL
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
  SENS_UNROLL
  for (int j = 0; j < N; ++j) r.g[j] = a.v * b.g[j] + a.g[j] * b.v;
  int row = 0;
  SENS_UNROLL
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
  SENS_UNROLL
  for (int j = 0; j < N; ++j) r.g[j] = a.g[j] * s;
  for (int i = 0; i < HyperDual<N>::hess_size; ++i) r.h[i] = a.h[i] * s;
  return r;
}

template <int N>
SENS_HD constexpr HyperDual<N> operator*(double s, const HyperDual<N>& b) {
  HyperDual<N> r;
  r.v = s * b.v;
  SENS_UNROLL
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
  SENS_UNROLL
  for (int j = 0; j < N; ++j) q.g[j] = (a.g[j] - q.v * b.g[j]) * inv;
  int row = 0;
  SENS_UNROLL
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
  SENS_UNROLL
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
  SENS_UNROLL
  for (int j = 0; j < N; ++j) q.g[j] = c * b.g[j];
  int row = 0;
  SENS_UNROLL
  for (int j = 0; j < N; ++j) {
    for (int k = j; k < N; ++k) {
      const int i = row + k - j;
      q.h[i] = -(q.v * b.h[i] + q.g[j] * b.g[k] + q.g[k] * b.g[j]) * inv;
    }
    row += N - j;
  }
  return q;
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
