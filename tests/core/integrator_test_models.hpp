// The models of the integrator tests (test_erk.cpp, test_integrator_methods.cpp): the two-body
// problem with mu = 1 in double, complex-step and dual scalars, and the planar Kepler orbit it
// integrates, in closed form.
#pragma once

#include <cmath>
#include <complex>
#include <sens/scalar/dual.hpp>

namespace sens_test {

using cplx = std::complex<double>;

// r^-3 from r^2. The complex overload is the complex-step rule of the holomorphic function
// s -> s^(-3/2): real part computed exactly as in the double overload (so a complex run has the
// same real parts as the double run, bit for bit), imaginary part its first-order derivative.
inline double inv_r3(double r2) { return 1.0 / (r2 * std::sqrt(r2)); }
inline cplx inv_r3(const cplx& r2) {
  const double q = inv_r3(r2.real());
  return {q, -1.5 * q / r2.real() * r2.imag()};
}

// Dual numbers: the plain formula (the dual header keeps the value part bit-identical to double).
template <int N>
sens::Dual<N> inv_r3(const sens::Dual<N>& r2) {
  return 1.0 / (r2 * sqrt(r2));
}

// Two-body problem with mu = 1: x = (r, v), r'' = -r / |r|^3.
struct TwoBody {
  template <class S>
  void operator()(double, const S* x, S* dx) const {
    const S r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const S q = inv_r3(r2);
    for (int i = 0; i < 3; ++i) {
      dx[i] = x[3 + i];
      dx[3 + i] = -(q * x[i]);
    }
  }
};

// Planar Kepler orbit with a = mu = 1 (period 2 pi), eccentricity e, periapsis on +x at t = 0:
// solves Kepler's equation E - e sin E = t by Newton's method.
inline void kepler_state(double e, double t, double* s) {
  double ea = t;
  for (int it = 0; it < 60; ++it) ea -= (ea - e * std::sin(ea) - t) / (1.0 - e * std::cos(ea));
  const double b = std::sqrt(1.0 - e * e), den = 1.0 - e * std::cos(ea);
  s[0] = std::cos(ea) - e;
  s[1] = b * std::sin(ea);
  s[2] = 0.0;
  s[3] = -std::sin(ea) / den;
  s[4] = b * std::cos(ea) / den;
  s[5] = 0.0;
}

}  // namespace sens_test
