// The analytic Kepler map of the reference orbit's tests: x0 -> x(t) in closed form (Lagrange f
// and g functions, Kepler's equation in the eccentric-anomaly difference), written once as a
// template over the scalar; at HyperDual<6> seeded with the identity its gradient parts are the
// exact STM and its Hessian parts the exact STT (tests/physics/test_kepler_reference.cpp checks
// it; bench/work_precision.cpp measures the integrator against it).
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sens/scalar/hyper_dual.hpp>
#include <vector>

#include "sens_test/reference_orbit.hpp"

namespace sens_test {

inline double val(double x) { return x; }
inline double val(long double x) { return static_cast<double>(x); }
template <int N>
inline double val(const sens::HyperDual<N>& x) {
  return x.v;
}

// Keplerian (elliptic) motion over a time dt from the Cartesian state x0, for any scalar T.
//
// With r0 = |r0|, sigma0 = r0.v0 / sqrt(mu), the vis-viva semi-major axis a = 1 / (2/r0 - v0^2/mu)
// and the mean motion n = sqrt(mu / a^3), the eccentric-anomaly difference dE solves Kepler's
// equation written relative to the initial point (Battin, "An Introduction to the Mathematics and
// Methods of Astrodynamics", ch. 4, the initial-value problem):
//
//   n tau = dE + s (1 - cos dE) - c sin dE,   s = sigma0 / sqrt(a) = e sin E0,  c = 1 - r0/a = e cos E0,
//
// whose derivative is r/a = 1 + s sin dE - c cos dE (> 0, so Newton converges from dE = n tau).
// Whole revolutions are removed first: tau = dt - k P with P = 2 pi / n and k = round(dt / P), so
// that dE stays in [-pi, pi]; k P keeps its dependence on x0 through a, the secular term of the
// STM. Then (Lagrange coefficients)
//
//   f = 1 - (a/r0)(1 - cos dE),          g = tau + (sin dE - dE) / n,
//   fdot = -sqrt(mu a) sin dE / (r r0),  gdot = 1 - (a/r)(1 - cos dE),
//   r(t) = f r0 + g v0,                  v(t) = fdot r0 + gdot v0,
//
// with 1 - cos dE written as 2 sin^2(dE/2) (no cancellation near whole revolutions).
template <class T>
inline std::array<T, 6> kepler(const std::array<T, 6>& x0, double dt, double mu) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T r0 = sqrt(x0[0] * x0[0] + x0[1] * x0[1] + x0[2] * x0[2]);
  const T v02 = x0[3] * x0[3] + x0[4] * x0[4] + x0[5] * x0[5];
  const T rv = x0[0] * x0[3] + x0[1] * x0[4] + x0[2] * x0[5];
  const T a = 1.0 / (2.0 / r0 - v02 / mu);
  const T sqrt_a = sqrt(a);
  const T n = sqrt(mu) / (a * sqrt_a);
  const T period = (2.0 * std::numbers::pi) / n;
  const double k = std::round(dt / val(period));
  const T tau = dt - k * period;
  const T mean = n * tau;
  const T s = rv / (sqrt(mu) * sqrt_a);
  const T c = 1.0 - r0 / a;

  // Newton on F(dE) = dE + s (1 - cos dE) - c sin dE - n tau. Once the value has converged, a few
  // more iterations converge the derivative parts (the iteration map has zero derivative at the
  // root, so each iteration adds at least one correct derivative order).
  T dE = mean;
  int converged = 0;
  for (int it = 0; it < 100 && converged < 4; ++it) {
    const T sh = sin(0.5 * dE);
    const T F = dE + s * (2.0 * sh * sh) - c * sin(dE) - mean;
    const T dF = 1.0 + s * sin(dE) - c * cos(dE);
    const T step = F / dF;
    dE = dE - step;
    if (std::abs(val(step)) <= 4.0 * std::numeric_limits<double>::epsilon() * (1.0 + std::abs(val(dE)))) ++converged;
  }
  const T sin_e = sin(dE);
  const T sh = sin(0.5 * dE);
  const T one_minus_cos = 2.0 * sh * sh;
  const T r = a * (1.0 + s * sin_e - c * (1.0 - one_minus_cos));
  const T f = 1.0 - (a / r0) * one_minus_cos;
  const T g = tau + (sin_e - dE) / n;
  const T fdot = -(sqrt(mu * a) * sin_e) / (r * r0);
  const T gdot = 1.0 - (a / r) * one_minus_cos;
  std::array<T, 6> x;
  for (int i = 0; i < 3; ++i) {
    x[i] = f * x0[i] + g * x0[i + 3];
    x[i + 3] = fdot * x0[i] + gdot * x0[i + 3];
  }
  return x;
}

struct KeplerReference {
  std::vector<double> xf, stm, stt;  // the layouts of sens::Result
};

// The analytic state, STM and STT: the Kepler map at HyperDual<6> seeded with the identity.
inline KeplerReference kepler_reference(const std::array<double, 6>& x0, double dt) {
  std::array<sens::HyperDual<6>, 6> z;
  for (int j = 0; j < 6; ++j) z[j] = sens::HyperDual<6>::variable(x0[j], j);
  const std::array<sens::HyperDual<6>, 6> x = kepler(z, dt, kMu);
  KeplerReference ref{std::vector<double>(6), std::vector<double>(36), std::vector<double>(216)};
  for (int i = 0; i < 6; ++i) {
    ref.xf[i] = x[i].v;
    for (int j = 0; j < 6; ++j) {
      ref.stm[i * 6 + j] = x[i].g[j];
      for (int k = 0; k < 6; ++k) ref.stt[i * 36 + j * 6 + k] = x[i].hess(j, k);
    }
  }
  return ref;
}

}  // namespace sens_test
