// Tests of the model library against physics: each right-hand side against an independent
// evaluation, each Jacobian (from the model's one source, through dual / hyper-dual numbers)
// against central differences, and the invariants each system must keep (energy, angular
// momentum, Jacobi constant, symplectic STMs, periodic orbits).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <sens/backends/variational.hpp>
#include <sens/diff/pointwise.hpp>
#include <sens/dynamics.hpp>
#include <sens/engine.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/cr3bp.hpp>
#include <sens/models/orbit_raising.hpp>
#include <sens/models/shuttle_reentry.hpp>
#include <sens/models/two_body.hpp>
#include <sens/models/two_body_j2.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <span>
#include <vector>

#include "sens_test/compare.hpp"
#include "sens_test/owned_backend.hpp"

namespace {

using sens_test::nan_max;  // std::max(worst, NaN) would keep `worst`

using Vec = std::vector<double>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

// The model's parameters: `p`, or its defaults when p is empty.
Vec params_or_defaults(const sens::Dynamics& d, const Vec& p) { return p.empty() ? sens::default_parameters(d) : p; }

Vec eval_rhs(const sens::Dynamics& d, const Vec& x, const Vec& u = {}, double t = 0.0, const Vec& p = {}) {
  Vec f(x.size());
  const Vec params = params_or_defaults(d, p);
  d.rhs(t, x.data(), u.empty() ? nullptr : u.data(), params.data(), f.data());
  return f;
}

// f, f_x, f_u (and f_zz over z = (x, u)) of the model's rhs at (t, x, u), by the engine's pointwise
// dual / hyper-dual schemes (sens/diff/pointwise.hpp). Row-major: fx[i*n + j], fu[i*m + j],
// fzz[(i*w + j)*w + k].
struct RhsDerivatives {
  Vec f, fx, fu, fzz;
};
RhsDerivatives rhs_derivatives(const sens::Dynamics& d, double t, const Vec& x, const Vec& u, int order) {
  const int n = d.state_dim(), m = d.control_dim(), w = n + m;
  const Vec params = sens::default_parameters(d);
  Vec z = x;
  z.insert(z.end(), u.begin(), u.end());
  auto F = [&](const auto* zz, auto* out) { d.rhs(t, zz, zz + n, params.data(), out); };
  RhsDerivatives r;
  r.f.resize(n);
  Vec jac(static_cast<std::size_t>(n) * w);
  if (order == 1) {
    sens::diff::dual_jacobian(F, w, n, z.data(), r.f.data(), jac.data());
  } else {
    r.fzz.resize(static_cast<std::size_t>(n) * w * w);
    sens::diff::hyperdual_hessian(F, w, n, z.data(), r.f.data(), jac.data(), r.fzz.data());
  }
  r.fx.resize(static_cast<std::size_t>(n) * n);
  r.fu.resize(static_cast<std::size_t>(n) * m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) r.fx[i * n + j] = jac[i * w + j];
    for (int j = 0; j < m; ++j) r.fu[i * m + j] = jac[i * w + n + j];
  }
  return r;
}

// Richardson-extrapolated central difference of g along coordinate j of z (step hs):
// (4 D(h/2) - D(h)) / 3 with D(h) = (g(z + h e_j) - g(z - h e_j)) / (2h); error O(h^4).
template <class G>
Vec central_difference(G&& g, Vec z, int j, double hs) {
  auto diff = [&](double h) {
    Vec zp = z, zm = z;
    zp[j] += h;
    zm[j] -= h;
    Vec gp = g(zp), gm = g(zm);
    for (std::size_t i = 0; i < gp.size(); ++i) gp[i] = (gp[i] - gm[i]) / (2.0 * h);
    return gp;
  };
  Vec d1 = diff(hs), d2 = diff(0.5 * hs);
  for (std::size_t i = 0; i < d1.size(); ++i) d1[i] = (4.0 * d2[i] - d1[i]) / 3.0;
  return d1;
}

// Checks f_x, f_u (dual numbers) and f_zz (hyper-dual numbers) from rhs_derivatives against
// Richardson central differences of the double rhs (resp. of the dual Jacobian). `scale` gives the
// natural scale of each z = (x, u) component: steps are 1e-3 * scale, and each entry is compared,
// after scaling the derivative to those units, relative to the largest scaled entry of its row.
void expect_derivatives_match_central_differences(const sens::Dynamics& d, const Vec& x, const Vec& u, const Vec& scale,
                                                  double tol = 1e-8) {
  const int n = d.state_dim(), m = d.control_dim(), w = n + m;
  ASSERT_EQ(static_cast<int>(scale.size()), w);
  Vec z = x;
  z.insert(z.end(), u.begin(), u.end());
  auto split_rhs = [&](const Vec& zz) {
    const Vec xx(zz.begin(), zz.begin() + n), uu(zz.begin() + n, zz.end());
    return eval_rhs(d, xx, uu);
  };
  const RhsDerivatives d1 = rhs_derivatives(d, 0.0, x, u, 1);
  const Vec f = eval_rhs(d, x, u);
  for (int i = 0; i < n; ++i) EXPECT_EQ(d1.f[i], f[i]) << "dual value part differs from the double rhs, row " << i;

  // ad(i, j) = d f_i / d z_j from the dual run.
  auto ad = [&](const RhsDerivatives& r, int i, int j) { return j < n ? r.fx[i * n + j] : r.fu[i * m + (j - n)]; };
  std::vector<Vec> fd(w);
  for (int j = 0; j < w; ++j) fd[j] = central_difference(split_rhs, z, j, 1e-3 * scale[j]);
  for (int i = 0; i < n; ++i) {
    double row = std::abs(f[i]);
    for (int j = 0; j < w; ++j) row = std::max(row, std::abs(ad(d1, i, j)) * scale[j]);
    if (row == 0.0) row = 1.0;
    for (int j = 0; j < w; ++j)
      EXPECT_NEAR(ad(d1, i, j) * scale[j], fd[j][i] * scale[j], tol * row)
          << d.name() << ": d f_" << i << " / d z_" << j;
  }

  // Second derivatives: f_zz[i][j][k] against central differences of the dual Jacobian in z_k.
  const RhsDerivatives d2 = rhs_derivatives(d, 0.0, x, u, 2);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(d2.f[i], f[i]);
    // The value parts are the double program's; the derivative parts of the two scalar types may
    // round differently.
    for (int j = 0; j < w; ++j)
      EXPECT_NEAR(ad(d2, i, j), ad(d1, i, j), 1e-14 * std::abs(ad(d1, i, j))) << "hyper-dual and dual gradients differ";
  }
  auto jac_flat = [&](const Vec& zz) {  // [i*w + j] = d f_i / d z_j at zz
    const Vec xx(zz.begin(), zz.begin() + n), uu(zz.begin() + n, zz.end());
    const RhsDerivatives r = rhs_derivatives(d, 0.0, xx, uu, 1);
    Vec out(static_cast<std::size_t>(n) * w);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < w; ++j) out[i * w + j] = ad(r, i, j);
    return out;
  };
  std::vector<Vec> fdj(w);
  for (int k = 0; k < w; ++k) fdj[k] = central_difference(jac_flat, z, k, 1e-3 * scale[k]);
  for (int i = 0; i < n; ++i) {
    double row = std::abs(f[i]);
    for (int j = 0; j < w; ++j)
      for (int k = 0; k < w; ++k) row = std::max(row, std::abs(d2.fzz[(i * w + j) * w + k]) * scale[j] * scale[k]);
    if (row == 0.0) row = 1.0;
    for (int j = 0; j < w; ++j)
      for (int k = 0; k < w; ++k) {
        const double h = d2.fzz[(i * w + j) * w + k];
        EXPECT_EQ(h, d2.fzz[(i * w + k) * w + j]) << "f_zz not symmetric";
        EXPECT_NEAR(h * scale[j] * scale[k], fdj[k][i * w + j] * scale[j] * scale[k], 10 * tol * row)
            << d.name() << ": d2 f_" << i << " / d z_" << j << " d z_" << k;
      }
  }
}

// State-only propagation with the RK8(7) driver.
Vec integrate(const sens::Dynamics& d, Vec x, double t0, double tf, double tol, const Vec& u = {}, const Vec& p = {}) {
  const Vec params = params_or_defaults(d, p);
  auto f = [&](double t, const double* y, double* dy) {
    d.rhs(t, y, u.empty() ? nullptr : u.data(), params.data(), dy);
  };
  sens::IntegratorOptions opt;
  opt.rtol = opt.atol = tol;
  sens::IntegratorWorkspace<double> ws;
  ws.resize(d.state_dim());
  const sens::IntegrationStats st =
      sens::integrate_adaptive(f, d.state_dim(), d.state_dim(), t0, tf, x.data(), opt, ws);
  EXPECT_EQ(st.status, sens::IntegrationStatus::success);
  return x;
}

sens::Result propagate_stm(const sens::Dynamics& d, const Vec& x0, double tf, double tol, const Vec& u = {},
                           int order = 1) {
  sens::Problem pb;
  pb.x0 = x0;
  pb.u = u;
  pb.t0 = 0.0;
  pb.tf = tf;
  pb.order = order;
  pb.integrator.rtol = pb.integrator.atol = tol;
  return sens::propagate(d, *sens::backends::variational::create(), pb);
}

Mat6 to_mat6(const Vec& stm) {
  Mat6 M;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) M(i, j) = stm[i * 6 + j];
  return M;
}

// The canonical symplectic form J = [[0, I], [-I, 0]] on R^6.
Mat6 symplectic_j() {
  Mat6 J = Mat6::Zero();
  J.block<3, 3>(0, 3).setIdentity();
  J.block<3, 3>(3, 0) = -Eigen::Matrix3d::Identity();
  return J;
}

// ---------------------------------------------------------------------------------------------
// two_body_j2
// ---------------------------------------------------------------------------------------------

constexpr double kMuEarth = 398600.4418, kJ2 = 1.08262668e-3, kRe = 6378.137;

// U = -mu/r + (mu J2 R^2 / 2)(3 z^2 r^-5 - r^-3), in long double.
long double j2_potential(const long double* r) {
  const long double mu = kMuEarth, j2 = kJ2, re = kRe;
  const long double rn = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  return -mu / rn + 0.5L * mu * j2 * re * re * (3.0L * r[2] * r[2] / std::pow(rn, 5) - 1.0L / std::pow(rn, 3));
}

double j2_energy(const Vec& x) {
  const long double r[3] = {x[0], x[1], x[2]};
  return static_cast<double>(0.5L * ((long double)x[3] * x[3] + (long double)x[4] * x[4] + (long double)x[5] * x[5]) +
                             j2_potential(r));
}

TEST(TwoBodyJ2, RhsIsMinusGradientOfThePotential) {
  const sens::Dynamics& d = sens_in_tree::model("two_body_j2");
  const Vec x = {4100.0, -3300.0, 4650.0, 1.2, 5.9, -3.4};
  const Vec f = eval_rhs(d, x);
  // Term-by-term derivative of U (expanded form, written independently of the model's factoring):
  //   dU/dx = mu x r^-3 + (mu J2 R^2 / 2)(3 x r^-5 - 15 z^2 x r^-7), same for y,
  //   dU/dz = mu z r^-3 + (mu J2 R^2 / 2)(9 z r^-5 - 15 z^3 r^-7).
  const long double mu = kMuEarth, c = 0.5L * kMuEarth * kJ2 * kRe * kRe;
  const long double X = x[0], Y = x[1], Z = x[2];
  const long double r = std::sqrt(X * X + Y * Y + Z * Z);
  const long double r3 = r * r * r, r5 = r3 * r * r, r7 = r5 * r * r;
  const long double ax = -(mu * X / r3 + c * (3 * X / r5 - 15 * Z * Z * X / r7));
  const long double ay = -(mu * Y / r3 + c * (3 * Y / r5 - 15 * Z * Z * Y / r7));
  const long double az = -(mu * Z / r3 + c * (9 * Z / r5 - 15 * Z * Z * Z / r7));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(f[i], x[3 + i]);
  EXPECT_NEAR(f[3], static_cast<double>(ax), 1e-15 * std::abs((double)ax));
  EXPECT_NEAR(f[4], static_cast<double>(ay), 1e-15 * std::abs((double)ay));
  EXPECT_NEAR(f[5], static_cast<double>(az), 1e-15 * std::abs((double)az));
  // The J2 part is a small (~1e-3) correction that must be there.
  const long double kepler_z = -mu * Z / r3;
  EXPECT_GT(std::abs((double)(az - kepler_z)), 1e-4 * std::abs((double)kepler_z));

  // And -grad U by central differences of the potential itself (ties the energy used below to f).
  for (int i = 0; i < 3; ++i) {
    long double rp[3] = {X, Y, Z}, rm[3] = {X, Y, Z};
    const long double h = 1e-2L;
    rp[i] += h;
    rm[i] -= h;
    const double g = static_cast<double>(-(j2_potential(rp) - j2_potential(rm)) / (2 * h));
    EXPECT_NEAR(f[3 + i], g, 1e-9 * std::abs(f[3 + i]));
  }
}

TEST(TwoBodyJ2, ReducesToTwoBodyWhenJ2IsZero) {
  const sens::Dynamics& d = sens_in_tree::model("two_body_j2");
  sens::Problem no_j2;
  sens::set_parameter(no_j2, d, "j2", 0.0);
  const sens::Dynamics& kepler = sens_in_tree::model("two_body");
  const Vec x = {-5100.0, 2200.0, -3900.0, -2.5, -4.9, 3.1};
  const Vec f = eval_rhs(d, x, {}, 0.0, no_j2.params), g = eval_rhs(kepler, x);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f[i], g[i], 1e-15 * std::abs(g[i])) << i;
}

TEST(TwoBodyJ2, DerivativesMatchCentralDifferences) {
  const sens::Dynamics& d = sens_in_tree::model("two_body_j2");
  const Vec x = {4100.0, -3300.0, 4650.0, 1.2, 5.9, -3.4};
  expect_derivatives_match_central_differences(d, x, {}, {7000, 7000, 7000, 7.5, 7.5, 7.5});
}

// A 7000 km, 51.6 deg inclined, slightly eccentric LEO orbit (period ~ 5830 s).
Vec leo_state() {
  const double r = 7000.0, v = 1.01 * std::sqrt(kMuEarth / r), inc = 51.6 * deg;
  return {r, 0.0, 0.0, 0.0, v * std::cos(inc), v * std::sin(inc)};
}

TEST(TwoBodyJ2, ConservesEnergyAndPolarAngularMomentumOverTenOrbits) {
  const sens::Dynamics& d = sens_in_tree::model("two_body_j2");
  const Vec x0 = leo_state();
  const double period = 2 * pi * std::sqrt(std::pow(7000.0, 3) / kMuEarth);
  const double e0 = j2_energy(x0), hz0 = x0[0] * x0[4] - x0[1] * x0[3];
  Vec x = x0;
  double t = 0.0;
  double max_de = 0.0, max_dh = 0.0, max_dinc = 0.0;
  for (int k = 0; k < 10; ++k) {  // sampled once per orbit
    x = integrate(d, x, t, t + period, 1e-13);
    t += period;
    max_de = nan_max(max_de, std::abs(j2_energy(x) - e0) / std::abs(e0));
    max_dh = nan_max(max_dh, std::abs(x[0] * x[4] - x[1] * x[3] - hz0) / std::abs(hz0));
    // The total angular momentum is NOT conserved (J2 precesses the orbit plane): its x, y
    // components change; only the polar component is an integral.
    const double hx = x[1] * x[5] - x[2] * x[4];
    max_dinc = nan_max(max_dinc, std::abs(hx));
  }
  // Measured with g++ 12 / x86-64: 2.3e-13 and 1.2e-13.
  EXPECT_LT(max_de, 1e-12) << "relative energy drift";
  EXPECT_LT(max_dh, 1e-12) << "relative drift of h_z";
  // Nodal regression of ~5 deg/day moves h_x by much more than rounding over ~16 hours.
  EXPECT_GT(max_dinc, 1.0);
}

TEST(TwoBodyJ2, StmIsSymplecticAndPredictsPerturbedTrajectory) {
  const sens::Dynamics& d = sens_in_tree::model("two_body_j2");
  const Vec x0 = leo_state();
  const double tf = 6000.0;
  const sens::Result r = propagate_stm(d, x0, tf, 1e-13);
  ASSERT_EQ(r.stm.size(), 36u);
  const Mat6 P = to_mat6(r.stm), J = symplectic_j();
  EXPECT_NEAR(P.determinant(), 1.0, 1e-9);
  const double s = P.norm();
  EXPECT_LT((P.transpose() * J * P - J).norm(), 1e-11 * s * s);
  // x(x0 + dx) - x(x0) - Phi dx = O(|dx|^2); with dx ~ 1 m and 1 mm/s the remainder is ~ 1e-6 km.
  const Vec dx = {1e-3, -2e-3, 1.5e-3, 1e-6, -1e-6, 2e-6};
  Vec xp = x0, xm = x0;
  for (int i = 0; i < 6; ++i) xp[i] += dx[i], xm[i] -= dx[i];
  const Vec fp = integrate(d, xp, 0.0, tf, 1e-13), fm = integrate(d, xm, 0.0, tf, 1e-13);
  for (int i = 0; i < 6; ++i) {
    double pred = 0.0;
    for (int j = 0; j < 6; ++j) pred += r.stm[i * 6 + j] * dx[j];
    const double central = 0.5 * (fp[i] - fm[i]);  // second-order terms cancel
    EXPECT_NEAR(pred, central, 1e-6 * std::max(1.0, std::abs(pred))) << i;
  }
}

// ---------------------------------------------------------------------------------------------
// cr3bp
// ---------------------------------------------------------------------------------------------

constexpr double kMuEm = 0.01215058560962404;

// Omega = (x^2 + y^2)/2 + (1 - mu)/r1 + mu/r2, in long double.
long double cr3bp_omega(const long double* q, long double mu) {
  const long double r1 = std::sqrt((q[0] + mu) * (q[0] + mu) + q[1] * q[1] + q[2] * q[2]);
  const long double r2 = std::sqrt((q[0] - 1 + mu) * (q[0] - 1 + mu) + q[1] * q[1] + q[2] * q[2]);
  return 0.5L * (q[0] * q[0] + q[1] * q[1]) + (1 - mu) / r1 + mu / r2;
}

double jacobi(const Vec& x, double mu = kMuEm) {
  const long double q[3] = {x[0], x[1], x[2]};
  return static_cast<double>(2 * cr3bp_omega(q, mu) -
                             ((long double)x[3] * x[3] + (long double)x[4] * x[4] + (long double)x[5] * x[5]));
}

// The collinear point L1 between the primaries: dOmega/dx = 0 on (-mu, 1 - mu), by bisection.
double l1_position(double mu) {
  auto g = [mu](double x) {
    const double d1 = x + mu, d2 = x - 1 + mu;
    return x - (1 - mu) / (d1 * d1) + mu / (d2 * d2);  // dOmega/dx for -mu < x < 1 - mu
  };
  double lo = 0.5, hi = 1 - mu - 1e-6;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(Cr3bp, RhsMatchesHandComputedValueAndPseudoPotential) {
  const sens::Dynamics& d = sens_in_tree::model("cr3bp");
  const Vec x = {0.45, -0.6, 0.2, 0.3, -0.15, 0.05};
  const Vec f = eval_rhs(d, x);
  const long double mu = kMuEm, X = x[0], Y = x[1], Z = x[2];
  const long double r1 = std::sqrt((X + mu) * (X + mu) + Y * Y + Z * Z);
  const long double r2 = std::sqrt((X - 1 + mu) * (X - 1 + mu) + Y * Y + Z * Z);
  const long double ax = 2 * x[4] + X - (1 - mu) * (X + mu) / (r1 * r1 * r1) - mu * (X - 1 + mu) / (r2 * r2 * r2);
  const long double ay = -2 * x[3] + Y - (1 - mu) * Y / (r1 * r1 * r1) - mu * Y / (r2 * r2 * r2);
  const long double az = -(1 - mu) * Z / (r1 * r1 * r1) - mu * Z / (r2 * r2 * r2);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(f[i], x[3 + i]);
  EXPECT_NEAR(f[3], (double)ax, 1e-15);
  EXPECT_NEAR(f[4], (double)ay, 1e-15);
  EXPECT_NEAR(f[5], (double)az, 1e-15);
  // Acceleration = Coriolis + grad Omega, with grad Omega by central differences.
  const double coriolis[3] = {2 * x[4], -2 * x[3], 0.0};
  for (int i = 0; i < 3; ++i) {
    long double qp[3] = {X, Y, Z}, qm[3] = {X, Y, Z};
    const long double h = 1e-6L;
    qp[i] += h;
    qm[i] -= h;
    const double grad = (double)((cr3bp_omega(qp, mu) - cr3bp_omega(qm, mu)) / (2 * h));
    EXPECT_NEAR(f[3 + i], coriolis[i] + grad, 1e-10) << i;
  }
}

TEST(Cr3bp, CollinearPointL1IsAnEquilibrium) {
  const sens::Dynamics& d = sens_in_tree::model("cr3bp");
  const double xl1 = l1_position(kMuEm);
  EXPECT_NEAR(xl1, 0.8369, 1e-4);  // Earth-Moon L1, ~326 000 km from the Earth
  const Vec f = eval_rhs(d, {xl1, 0, 0, 0, 0, 0});
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f[i], 0.0, 1e-14) << i;
}

TEST(Cr3bp, DerivativesMatchCentralDifferences) {
  const sens::Dynamics& d = sens_in_tree::model("cr3bp");
  expect_derivatives_match_central_differences(d, {0.45, -0.6, 0.2, 0.3, -0.15, 0.05}, {}, {1, 1, 1, 1, 1, 1});
  // Close to the Moon, where the r2^-3 terms dominate.
  expect_derivatives_match_central_differences(d, {0.95, 0.03, -0.02, 0.1, 0.4, 0.2}, {}, {0.05, 0.05, 0.05, 1, 1, 1});
}

TEST(Cr3bp, JacobiConstantIsConserved) {
  const sens::Dynamics& d = sens_in_tree::model("cr3bp");
  const Vec x0 = {0.45, -0.6, 0.2, 0.3, -0.15, 0.05};  // a generic 3-D arc, never near a primary
  const double c0 = jacobi(x0);
  Vec x = x0;
  for (int k = 0; k < 4; ++k) {
    x = integrate(d, x, 0.5 * k, 0.5 * (k + 1), 1e-13);
    EXPECT_NEAR(jacobi(x), c0, 1e-12 * std::abs(c0)) << "after t = " << 0.5 * (k + 1);
  }
}

// A planar Lyapunov orbit about Earth-Moon L1, found by differential correction: from
// (x0, 0, 0, 0, vy0, 0) find vy0 and the half period tau so that the orbit crosses the x axis
// perpendicularly at tau (y = vx = 0); symmetry about the x axis then closes it at 2 tau.
struct PeriodicOrbit {
  Vec x0;
  double period;
};

PeriodicOrbit l1_lyapunov_orbit(const sens::Dynamics& d, double amplitude) {
  const double mu = kMuEm, xl = l1_position(mu);
  // Linearisation about L1 (c2 = Omega_xx - 1 over 2): in-plane frequency w and the first guess
  // x = xl - A cos(w t), y = A (w^2 + 1 + 2 c2)/(2 w) sin(w t).
  const double c2 = (1 - mu) / std::pow(xl + mu, 3) + mu / std::pow(1 - mu - xl, 3);
  const double w = std::sqrt(0.5 * (2 - c2 + std::sqrt(9 * c2 * c2 - 8 * c2)));
  double vy0 = 0.5 * amplitude * (w * w + 1 + 2 * c2);
  double tau = pi / w;
  const double x_start = xl - amplitude;
  for (int it = 0; it < 30; ++it) {
    const Vec x0 = {x_start, 0, 0, 0, vy0, 0};
    const sens::Result r = propagate_stm(d, x0, tau, 1e-13);
    const Vec fx = eval_rhs(d, r.xf);
    const double res_y = r.xf[1], res_vx = r.xf[3];
    if (std::abs(res_y) < 1e-13 && std::abs(res_vx) < 1e-13) break;
    // [dy; dvx] = [[Phi_14, ydot], [Phi_34, vxdot]] [dvy0; dtau]
    const double a = r.stm[1 * 6 + 4], b = fx[1], c = r.stm[3 * 6 + 4], e = fx[3];
    const double det = a * e - b * c;
    vy0 -= (e * res_y - b * res_vx) / det;
    tau -= (-c * res_y + a * res_vx) / det;
  }
  return {{x_start, 0, 0, 0, vy0, 0}, 2 * tau};
}

TEST(Cr3bp, LyapunovOrbitMonodromyHasTheHamiltonianSpectrum) {
  const sens::Dynamics& d = sens_in_tree::model("cr3bp");
  const PeriodicOrbit orbit = l1_lyapunov_orbit(d, 0.01);
  EXPECT_NEAR(orbit.period, 2.69, 0.05);  // small L1 Lyapunov orbits: period ~ 2 pi / 2.334

  const sens::Result r = propagate_stm(d, orbit.x0, orbit.period, 1e-13);
  // Periodic: back to the start, and the Jacobi constant kept along the way.
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.xf[i], orbit.x0[i], 1e-10) << "not periodic, component " << i;
  EXPECT_NEAR(jacobi(r.xf), jacobi(orbit.x0), 1e-13);

  const Mat6 M = to_mat6(r.stm);
  EXPECT_NEAR(M.determinant(), 1.0, 1e-8);

  // Sharp forms of the trivial pair: the flow direction f(x0) is a right eigenvector of M with
  // eigenvalue 1, and grad C(x0) is a left one (the Jacobi constant is an integral).
  const Vec f0 = eval_rhs(d, orbit.x0);
  const Eigen::Map<const Eigen::Matrix<double, 6, 1>> fv(f0.data());
  const double mnorm = M.norm();
  EXPECT_LT((M * fv - fv).norm(), 1e-10 * mnorm * fv.norm());
  // grad C = (2 grad Omega, -2 v), with grad Omega = acceleration - Coriolis (2 vy, -2 vx, 0).
  const Eigen::Matrix<double, 6, 1> grad_c{2 * (f0[3] - 2 * f0[1]), 2 * (f0[4] + 2 * f0[0]), 2 * f0[5],
                                           -2 * orbit.x0[3],        -2 * orbit.x0[4],        -2 * orbit.x0[5]};
  EXPECT_LT((M.transpose() * grad_c - grad_c).norm(), 1e-10 * mnorm * grad_c.norm());

  // Spectrum: {1, 1} (a Jordan pair, so only sqrt(rounding)-accurate), a real reciprocal pair
  // lambda, 1/lambda (the unstable manifold of L1), and a unit-modulus conjugate pair (the
  // out-of-plane oscillation).
  Eigen::EigenSolver<Mat6> es(M);
  ASSERT_EQ(es.info(), Eigen::Success);
  std::vector<std::complex<double>> ev(es.eigenvalues().data(), es.eigenvalues().data() + 6);
  std::sort(ev.begin(), ev.end(), [](auto p, auto q) { return std::abs(p) > std::abs(q); });
  const std::complex<double> lmax = ev.front(), lmin = ev.back();
  EXPECT_GT(lmax.real(), 100.0);
  EXPECT_NEAR(lmax.imag(), 0.0, 1e-12 * lmax.real());
  EXPECT_NEAR(std::abs(lmax * lmin - 1.0), 0.0, 1e-8) << "reciprocal pair " << lmax << " " << lmin;
  // Measured: |lambda - 1| = 7.3e-7 for the trivial pair, det - 1 = 9e-11, lmax lmin - 1 = 8e-10.
  // The middle four: two at 1, two on the unit circle.
  std::vector<std::complex<double>> mid(ev.begin() + 1, ev.end() - 1);
  std::sort(mid.begin(), mid.end(), [](auto p, auto q) { return std::abs(p - 1.0) < std::abs(q - 1.0); });
  EXPECT_LT(std::abs(mid[0] - 1.0), 1e-5) << mid[0];
  EXPECT_LT(std::abs(mid[1] - 1.0), 1e-5) << mid[1];
  EXPECT_NEAR(std::abs(mid[2]), 1.0, 1e-9) << mid[2];
  EXPECT_NEAR(std::abs(mid[3]), 1.0, 1e-9) << mid[3];
  EXPECT_GT(std::abs(mid[2].imag()), 0.1);  // a genuine rotation, not a second trivial pair
  EXPECT_NEAR(std::abs(mid[2] * mid[3] - 1.0), 0.0, 1e-9);

  // Symplectic: the rotating-frame momenta are p = v + (-y, x, 0); in (q, p) the STM K M K^-1
  // preserves the canonical form J.
  Mat6 K = Mat6::Identity();
  K(3, 1) = -1.0;
  K(4, 0) = 1.0;
  const Mat6 Pc = K * M * K.inverse(), J = symplectic_j();
  EXPECT_LT((Pc.transpose() * J * Pc - J).norm(), 1e-11 * Pc.norm() * Pc.norm());
}

// ---------------------------------------------------------------------------------------------
// orbit_raising
// ---------------------------------------------------------------------------------------------

// The polar state (r, theta, v_r, v_t) of a planar Cartesian state (X, Y, VX, VY), long double.
std::array<long double, 4> polar_of(const long double* c) {
  const long double r = std::sqrt(c[0] * c[0] + c[1] * c[1]);
  return {r, std::atan2(c[1], c[0]), (c[0] * c[2] + c[1] * c[3]) / r, (c[0] * c[3] - c[1] * c[2]) / r};
}

TEST(OrbitRaising, RhsMatchesCartesianNewtonianMotion) {
  // Independent check of Eq. 51-54 (signs, and which component gets sin / cos): move the point in
  // Cartesian coordinates under a = -mu R/|R|^3 + T (cos(beta) e_t + sin(beta) e_r) and take the
  // time derivative of its polar coordinates by a central difference along that flow.
  const sens::Dynamics& d = sens_in_tree::model("orbit_raising");
  const double thrust = 0.01, mu = 1.0;
  const Vec x = {1.3, 0.4, 0.05, 0.85};
  for (double beta : {0.3, -1.1, 2.0}) {
    const Vec f = eval_rhs(d, x, {beta});
    const long double r = x[0], th = x[1];
    const long double er[2] = {std::cos(th), std::sin(th)}, et[2] = {-std::sin(th), std::cos(th)};
    const long double c[4] = {r * er[0], r * er[1], x[2] * er[0] + x[3] * et[0], x[2] * er[1] + x[3] * et[1]};
    auto accel = [&](const long double* s, long double* a) {
      const long double rr = std::sqrt(s[0] * s[0] + s[1] * s[1]);
      const long double e_r[2] = {s[0] / rr, s[1] / rr}, e_t[2] = {-e_r[1], e_r[0]};
      for (int k = 0; k < 2; ++k)
        a[k] = -mu * s[k] / (rr * rr * rr) +
               thrust * (std::cos((long double)beta) * e_t[k] + std::sin((long double)beta) * e_r[k]);
    };
    long double a[2];
    accel(c, a);
    const long double cdot[4] = {c[2], c[3], a[0], a[1]};
    const long double eps = 1e-6L;
    long double cp[4], cm[4];
    for (int k = 0; k < 4; ++k) cp[k] = c[k] + eps * cdot[k], cm[k] = c[k] - eps * cdot[k];
    const auto pp = polar_of(cp), pm = polar_of(cm);
    for (int i = 0; i < 4; ++i) {
      const double rate = (double)((pp[i] - pm[i]) / (2 * eps));
      EXPECT_NEAR(f[i], rate, 1e-11) << "beta = " << beta << ", component " << i;
    }
    // Hand-computed from Eq. 51-54.
    EXPECT_EQ(f[0], x[2]);
    EXPECT_NEAR(f[1], x[3] / x[0], 1e-16);
    EXPECT_NEAR(f[2], x[3] * x[3] / x[0] - mu / (x[0] * x[0]) + thrust * std::sin(beta), 1e-16);
    EXPECT_NEAR(f[3], -x[2] * x[3] / x[0] + thrust * std::cos(beta), 1e-16);
  }
}

TEST(OrbitRaising, EnergyRateIsThrustPower) {
  // E = (v_r^2 + v_t^2)/2 - mu/r, dE/dt = v_r dv_r/dt + v_t dv_t/dt + mu v_r / r^2 = T (v_r sin(beta) + v_t cos(beta)).
  const sens::Dynamics& d = sens_in_tree::model("orbit_raising");
  const double thrust = 0.01, mu = 1.0;
  const Vec x = {1.7, 2.1, -0.12, 0.7};
  auto energy_rate = [&](double beta) {
    const Vec f = eval_rhs(d, x, {beta});
    return x[2] * f[2] + x[3] * f[3] + mu * x[2] / (x[0] * x[0]);
  };
  EXPECT_NEAR(energy_rate(0.0), thrust * x[3], 1e-16) << "tangential thrust";
  EXPECT_NEAR(energy_rate(pi / 2), thrust * x[2], 1e-16) << "radial thrust";
  for (double beta : {0.4, -2.3, 3.0})
    EXPECT_NEAR(energy_rate(beta), thrust * (x[2] * std::sin(beta) + x[3] * std::cos(beta)), 1e-16) << beta;
}

TEST(OrbitRaising, WithoutThrustACircularOrbitStaysCircular) {
  const sens::Dynamics& d = sens_in_tree::model("orbit_raising");
  sens::Problem coast;
  sens::set_parameter(coast, d, "thrust", 0.0);
  Vec x = {1.0, 0.0, 0.0, 1.0};
  const int segments = 16;
  for (int k = 0; k < segments; ++k) {
    x = integrate(d, x, 2 * pi * k / segments, 2 * pi * (k + 1) / segments, 1e-13, {0.7}, coast.params);
    EXPECT_NEAR(x[0], 1.0, 1e-12) << "r at segment " << k;
    EXPECT_NEAR(x[2], 0.0, 1e-12) << "v_r at segment " << k;
    EXPECT_NEAR(x[3], 1.0, 1e-12) << "v_t at segment " << k;
  }
  EXPECT_NEAR(x[1], 2 * pi, 1e-11) << "one revolution in 2 pi";
}

TEST(OrbitRaising, WithoutThrustAnEllipseClosesAfterItsKeplerPeriod) {
  const sens::Dynamics& d = sens_in_tree::model("orbit_raising");
  sens::Problem coast;
  sens::set_parameter(coast, d, "thrust", 0.0);
  // Periapsis of an e = 0.3 ellipse with a = 1: r = 0.7, v_t = sqrt(mu (1 + e) / r_p).
  const Vec x0 = {0.7, 0.0, 0.0, std::sqrt(1.3 / 0.7)};
  const Vec x = integrate(d, x0, 0.0, 2 * pi, 1e-13, {0.0}, coast.params);
  EXPECT_NEAR(x[0], x0[0], 1e-11);
  EXPECT_NEAR(x[1], 2 * pi, 1e-11);
  EXPECT_NEAR(x[2], 0.0, 1e-11);
  EXPECT_NEAR(x[3], x0[3], 1e-11);
}

TEST(OrbitRaising, DerivativesMatchCentralDifferences) {
  const sens::Dynamics& d = sens_in_tree::model("orbit_raising");
  expect_derivatives_match_central_differences(d, {1.3, 0.4, 0.05, 0.85}, {0.3}, {1, 1, 1, 1, 1});
}

TEST(OrbitRaising, ControlSensitivityPredictsRepropagation) {
  const sens::Dynamics& d = sens_in_tree::model("orbit_raising");
  const Vec x0 = {1.0, 0.0, 0.0, 1.0};
  const double beta = 0.2, tf = 3.0;
  const sens::Result r = propagate_stm(d, x0, tf, 1e-13, {beta});
  ASSERT_EQ(r.dxf_du.size(), 4u);
  const double h = 1e-4;
  const Vec xp = integrate(d, x0, 0.0, tf, 1e-13, {beta + h}), xm = integrate(d, x0, 0.0, tf, 1e-13, {beta - h});
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.dxf_du[i], (xp[i] - xm[i]) / (2 * h), 1e-8) << i;
}

// ---------------------------------------------------------------------------------------------
// shuttle_reentry
// ---------------------------------------------------------------------------------------------

// Betts Example 6.1: initial state, and controls alpha = 17 deg, bank = -75 deg.
Vec betts_initial_state() { return {260000.0, 0.0, 0.0, 25600.0, -1.0 * deg, 90.0 * deg}; }
const Vec kShuttleControls = {17.0 * deg, -75.0 * deg};
// A second point, off the equator, so that the cos(theta) and sin(theta) terms of Eq. 45, 49 act.
const Vec kShuttlePoint2 = {180000.0, 30.0 * deg, 20.0 * deg, 21000.0, -2.5 * deg, 60.0 * deg};
const Vec kShuttleControls2 = {30.0 * deg, 20.0 * deg};

// Reference values computed independently (Python mpmath, 40 digits) from Eq. 44-49 with the
// models and constants of Betts Example 6.1 (weight 203000 lb, g0 32.174, S 2690, C_L, C_D, q fits,
// mu 0.14076539e17, Re 20902900, rho0 0.002378, h_r 23800).
TEST(ShuttleReentry, RhsMatchesIndependentEvaluationAtBettsInitialState) {
  const sens::Dynamics& d = sens_in_tree::model("shuttle_reentry");
  const Vec f = eval_rhs(d, betts_initial_state(), kShuttleControls);
  const double ref[6] = {-446.78160479445793,  0.0012094798442559203,  0.0,
                         -0.36961809364328644, -5.1801804601172692e-7, -6.5517792017322742e-5};
  EXPECT_NEAR(f[0], ref[0], 1e-13 * std::abs(ref[0]));
  EXPECT_NEAR(f[1], ref[1], 1e-13 * std::abs(ref[1]));
  EXPECT_NEAR(f[2], ref[2], 1e-18);  // cos(90 deg) is 6e-17 in double, not 0
  EXPECT_NEAR(f[3], ref[3], 1e-12 * std::abs(ref[3]));
  // gamma-dot is a near-cancellation of lift, centrifugal and gravity terms (~1e-3 each).
  EXPECT_NEAR(f[4], ref[4], 1e-13 * 1e-3);
  EXPECT_NEAR(f[5], ref[5], 1e-12 * std::abs(ref[5]));
}

TEST(ShuttleReentry, RhsMatchesIndependentEvaluationOffTheEquator) {
  const sens::Dynamics& d = sens_in_tree::model("shuttle_reentry");
  const Vec f = eval_rhs(d, kShuttlePoint2, kShuttleControls2);
  const double ref[6] = {-916.007134672056,   0.00091710743061020944, 0.00049755993371924671,
                         -51.211832519078948, 0.0029704697389768431,  0.0015822082281408702};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f[i], ref[i], 1e-12 * std::abs(ref[i])) << i;
}

TEST(ShuttleReentry, HeatingRateMatchesIndependentEvaluation) {
  using M = sens::models::ShuttleReentry;
  const sens::Dynamics& d = sens_in_tree::model("shuttle_reentry");
  const Vec params = sens::default_parameters(d);
  const double* p = params.data();
  const Vec x = betts_initial_state();
  // q_a(17 deg) = 0.7971307127763, q_r = 65.641596489402175, q = 52.324932597371428.
  EXPECT_NEAR(M::heating_rate(x.data(), kShuttleControls.data(), p), 52.324932597371428, 1e-12 * 52.3);
  EXPECT_NEAR(M::heating_rate(kShuttlePoint2.data(), kShuttleControls2.data(), p), 125.68594185476552, 1e-12 * 125.7);

  // Its gradient through dual numbers against central differences.
  using D = sens::Dual<8>;
  D z[8];
  for (int j = 0; j < 8; ++j) z[j] = D::variable(j < 6 ? x[j] : kShuttleControls[j - 6], j);
  const D q = M::heating_rate(z, z + 6, p);
  Vec zz = x;
  zz.insert(zz.end(), kShuttleControls.begin(), kShuttleControls.end());
  const Vec scale = {23800, 1, 1, 25600, 1, 1, 1, 1};
  auto qf = [&](const Vec& w) { return Vec{M::heating_rate(w.data(), w.data() + 6, p)}; };
  for (int j = 0; j < 8; ++j) {
    const double fd = central_difference(qf, zz, j, 1e-3 * scale[j])[0];
    EXPECT_NEAR(q.d[j] * scale[j], fd * scale[j], 1e-8 * q.v) << j;
  }
}

TEST(ShuttleReentry, SpecificEnergyDecaysAtTheDragPower) {
  // E = v^2/2 - mu/r: dE/dt = v dv/dt + (mu / r^2) dh/dt = -D v / m; lift does no work.
  const sens::Dynamics& d = sens_in_tree::model("shuttle_reentry");
  const double mu = 0.14076539e17, re = 20902900.0, mass = 203000.0 / 32.174;
  for (const auto& [x, u] :
       {std::pair{betts_initial_state(), kShuttleControls}, std::pair{kShuttlePoint2, kShuttleControls2}}) {
    const Vec f = eval_rhs(d, x, u);
    const double r = x[0] + re;
    const double rate = x[3] * f[3] + mu / (r * r) * f[0];
    const double ahat = u[0] / deg;
    const double cd = 0.07854 - 0.61592e-2 * ahat + 0.621408e-3 * ahat * ahat;
    const double drag = 0.5 * cd * 2690.0 * 0.002378 * std::exp(-x[0] / 23800.0) * x[3] * x[3];
    EXPECT_NEAR(rate, -drag * x[3] / mass, 1e-11 * std::abs(drag * x[3] / mass));
  }
}

TEST(ShuttleReentry, DerivativesIncludingControlJacobianMatchCentralDifferences) {
  const sens::Dynamics& d = sens_in_tree::model("shuttle_reentry");
  const Vec scale = {23800, 1, 1, 25600, 1, 1, 1, 1};
  expect_derivatives_match_central_differences(d, betts_initial_state(), kShuttleControls, scale);
  expect_derivatives_match_central_differences(d, kShuttlePoint2, kShuttleControls2, scale);
  // Spot checks of the control Jacobian's structure: alpha and bank do not enter h, phi, theta.
  const RhsDerivatives r = rhs_derivatives(d, 0.0, betts_initial_state(), kShuttleControls, 1);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) EXPECT_EQ(r.fu[i * 2 + j], 0.0);
  EXPECT_EQ(r.fu[3 * 2 + 1], 0.0);  // the bank angle does not change the drag
  EXPECT_LT(r.fu[3 * 2 + 0], 0.0);  // more incidence, more drag (alpha = 17 deg > the C_D minimum)
}

TEST(ShuttleReentry, ControlSensitivitiesOfAnEntryArcMatchRepropagation) {
  // The full width (6 states + 2 controls = 8 directions) through the variational backend.
  const sens::Dynamics& d = sens_in_tree::model("shuttle_reentry");
  const Vec x0 = betts_initial_state();
  const double tf = 200.0;
  const sens::Result r = propagate_stm(d, x0, tf, 1e-12, kShuttleControls);
  ASSERT_EQ(r.dxf_du.size(), 12u);
  EXPECT_LT(r.xf[0], x0[0]);  // descending
  const Vec scale = {23800, 1, 1, 25600, 1, 1};
  for (int j = 0; j < 2; ++j) {
    const double h = 1e-4;
    Vec up = kShuttleControls, um = kShuttleControls;
    up[j] += h;
    um[j] -= h;
    const Vec xp = integrate(d, x0, 0.0, tf, 1e-12, up), xm = integrate(d, x0, 0.0, tf, 1e-12, um);
    for (int i = 0; i < 6; ++i) {
      const double fd = (xp[i] - xm[i]) / (2 * h);
      EXPECT_NEAR(r.dxf_du[i * 2 + j] / scale[i], fd / scale[i], 1e-6 * std::max(1.0, std::abs(fd) / scale[i]))
          << "d x_" << i << " / d u_" << j;
    }
  }
}

}  // namespace
