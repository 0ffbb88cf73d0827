// Tests of the embedded Runge-Kutta integrator with the RK8(7)13M tableau (its default): the
// tableau's order conditions, its observed convergence order and embedded error estimate (suite
// Rk87), and the adaptive driver (suite ErkDriver): Kepler orbits, mesh replay, scalar-type
// independence of the mesh (complex step), the argument rule and every failure status.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>
#include <limits>
#include <numbers>
#include <sens/error.hpp>
#include <sens/integrator/integrate.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "integrator_test_models.hpp"
#include "sens_test/compare.hpp"

namespace {

using sens_test::max_abs_diff;  // NaN if either state is not finite

using sens::IntegrationStats;
using sens::IntegrationStatus;
using sens::IntegratorOptions;
using sens::IntegratorWorkspace;
using sens::Rk87Tableau;
using cplx = std::complex<double>;
using sens_test::kepler_state;
using sens_test::TwoBody;
using T = Rk87Tableau;
using LD = long double;

constexpr double pi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Models.

double kepler_energy(const double* x) {
  return 0.5 * (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]) - 1.0 / std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
}

// An inclined, eccentric bound orbit (no zero component), period about 10.
const double kInclined[6] = {1.0, 0.1, 0.05, -0.05, 1.1, 0.2};

// The start of most driver tests: the two-body rhs, the inclined orbit's state, a workspace.
struct InclinedStart {
  TwoBody f;
  double x[6];
  IntegratorWorkspace<double> ws;
  InclinedStart() { std::copy(kInclined, kInclined + 6, x); }
};

// Fixed uniform mesh of N steps on [t0, t0 + len].
template <class Rhs>
std::vector<double> solve_uniform(Rhs& f, int n, double t0, double len, int N, std::vector<double> x) {
  std::vector<double> t(N), h(N);
  for (int j = 0; j < N; ++j) {
    t[j] = t0 + len * j / N;
    h[j] = len / N;
  }
  IntegratorWorkspace<double> ws(n);
  const IntegrationStats st = sens::integrate_on_mesh(f, n, t.data(), h.data(), N, x.data(), ws);
  EXPECT_EQ(st.status, IntegrationStatus::success);
  EXPECT_EQ(st.steps, N);
  return x;
}

struct MeshRecorder {
  std::vector<double> t, h;
  void operator()(double tj, double hj, const double*, const double*) {
    t.push_back(tj);
    h.push_back(hj);
  }
};

// ---------------------------------------------------------------------------------------------
// Tableau.

// The row sums and the sparsity pattern of this tableau are checked with every method's
// (tests/core/test_integrator_methods.cpp, TableauOrder).

TEST(Rk87Tableau, QuadratureConditions) {
  // sum_s b_s c_s^k = 1/(k+1): k = 0..7 for the 8th-order weights, 0..6 for the embedded ones.
  for (int k = 0; k <= 7; ++k) {
    LD sb = 0, sbh = 0;
    for (int s = 0; s < T::stages; ++s) {
      const LD ck = std::pow(static_cast<LD>(T::c[s]), k);
      sb += T::b[s] * ck;
      sbh += T::bhat[s] * ck;
    }
    EXPECT_NEAR(static_cast<double>(sb), 1.0 / (k + 1), 1e-15) << "b, k = " << k;
    if (k <= 6) {
      EXPECT_NEAR(static_cast<double>(sbh), 1.0 / (k + 1), 1e-15) << "bhat, k = " << k;
    } else {
      // The embedded formula is of order 7 only: its degree-7 quadrature is off by about 1e-4.
      EXPECT_GT(std::fabs(static_cast<double>(sbh) - 1.0 / 8.0), 1e-6);
    }
  }
}

TEST(Rk87Tableau, BushyTreeConditions) {
  // sum_{s,j} b_s a_sj c_j^k = 1/((k+1)(k+2)), k = 0..6 (order 8), and k = 0..5 for bhat.
  for (int k = 0; k <= 6; ++k) {
    LD sb = 0, sbh = 0;
    for (int s = 0; s < T::stages; ++s) {
      LD ac = 0;
      for (int j = 0; j < s; ++j) ac += T::a[s][j] * std::pow(static_cast<LD>(T::c[j]), k);
      sb += T::b[s] * ac;
      sbh += T::bhat[s] * ac;
    }
    const double want = 1.0 / ((k + 1) * (k + 2));
    EXPECT_NEAR(static_cast<double>(sb), want, 1e-15) << "k = " << k;
    if (k <= 5) {
      EXPECT_NEAR(static_cast<double>(sbh), want, 1e-15) << "bhat, k = " << k;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Convergence order on fixed meshes. This pair was built with very small principal error
// coefficients, so the asymptotic regime (ratio 2^8 = 256 under halving) is narrow in double: the
// meshes below were chosen where the error is between 1e-9 and 1e-14, well above rounding.

TEST(Rk87, ConvergenceOrderRiccati) {
  // y' = y^2, y(0) = 1: y = 1 / (1 - t), nonlinear; on [0, 0.5].
  auto f = [](double, const double* y, double* d) { d[0] = y[0] * y[0]; };
  const double exact = 2.0;
  double err[3];
  const int N[3] = {4, 8, 16};
  for (int i = 0; i < 3; ++i) err[i] = std::fabs(solve_uniform(f, 1, 0.0, 0.5, N[i], {1.0})[0] - exact);
  EXPECT_GT(err[2], 1e-15);  // above rounding
  EXPECT_GT(err[0] / err[1], 200.0);
  EXPECT_LT(err[0] / err[1], 320.0);
  EXPECT_GT(err[1] / err[2], 200.0);
  EXPECT_LT(err[1] / err[2], 320.0);
}

TEST(Rk87, ConvergenceOrderKeplerArc) {
  // Two-body, e = 0.3, an arc of length 3 centred on apoapsis (t = pi).
  TwoBody f;
  const double e = 0.3, t0 = pi - 1.5, len = 3.0;
  std::vector<double> x0(6), ref(6);
  kepler_state(e, t0, x0.data());
  kepler_state(e, t0 + len, ref.data());
  double err[3];
  const int N[3] = {8, 16, 32};
  for (int i = 0; i < 3; ++i) err[i] = max_abs_diff(solve_uniform(f, 6, t0, len, N[i], x0), ref);
  EXPECT_GT(err[2], 1e-15);
  EXPECT_GT(err[0] / err[1], 200.0);
  EXPECT_LT(err[0] / err[1], 320.0);
  EXPECT_GT(err[1] / err[2], 200.0);
  EXPECT_LT(err[1] / err[2], 320.0);
}

TEST(Rk87, LinearProblemConvergesAtLeastAtOrder8) {
  // x'' = -x. For linear problems the 8th-order formula is nearly of order 9 (its stability
  // polynomial matches the z^9 term of exp(z) to 0.13%), so the observed ratio lies between 2^8
  // and 2^9.
  auto f = [](double, const double* x, double* d) {
    d[0] = x[1];
    d[1] = -x[0];
  };
  const double ref[2] = {std::cos(4.0), -std::sin(4.0)};
  const double e1 = max_abs_diff(solve_uniform(f, 2, 0.0, 4.0, 8, {1.0, 0.0}), ref);
  const double e2 = max_abs_diff(solve_uniform(f, 2, 0.0, 4.0, 16, {1.0, 0.0}), ref);
  EXPECT_GT(e2, 1e-14);
  EXPECT_GT(e1 / e2, 200.0);
  EXPECT_LT(e1 / e2, 560.0);
}

TEST(Rk87, EmbeddedEstimateScalesAsH8) {
  // est = y8 - y7 is the local error of the 7th-order formula: O(h^8). atol = 1, rtol = 0 makes
  // the error norm the plain max norm of the estimate.
  TwoBody f;
  IntegratorOptions opt;
  opt.rtol = 0.0;
  opt.atol = 1.0;
  IntegratorWorkspace<double> ws(6);
  double x0[6], x1[6];
  kepler_state(0.5, 0.0, x0);  // periapsis of an e = 0.5 orbit
  // Estimates 2.4e-10, 9.0e-13, 3.6e-15 here; their rounding noise is about 1e-17.
  double est[3];
  const double h[3] = {0.08, 0.04, 0.02};
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(sens::do_step(f, 6, 0.0, h[i], x0, x1, 6, opt, &est[i], ws));
  EXPECT_GT(est[2], 1e-15);
  EXPECT_GT(est[0] / est[1], 200.0);
  EXPECT_LT(est[0] / est[1], 320.0);
  EXPECT_GT(est[1] / est[2], 200.0);
  EXPECT_LT(est[1] / est[2], 320.0);

  // The estimate bounds the error of the propagated 8th-order solution, which is smaller by a
  // factor O(h) (0.18 at h = 0.04).
  double xr[6];
  kepler_state(0.5, h[1], xr);
  ASSERT_TRUE(sens::do_step(f, 6, 0.0, h[1], x0, x1, 6, opt, &est[1], ws));
  EXPECT_LT(max_abs_diff(x1, xr), 0.5 * est[1]);
}

// ---------------------------------------------------------------------------------------------
// Adaptive driver.

TEST(ErkDriver, AdaptiveKeplerTenRevolutions) {
  TwoBody f;
  for (double e : {0.0, 0.5, 0.9}) {
    double x[6], ref[6];
    kepler_state(e, 0.0, x);
    const double e0 = kepler_energy(x);
    IntegratorWorkspace<double> ws;
    const double tf = 20.0 * pi;
    const IntegrationStats st = sens::integrate_adaptive(f, 6, 6, 0.0, tf, x, IntegratorOptions{}, ws);
    ASSERT_EQ(st.status, IntegrationStatus::success) << "e = " << e;
    EXPECT_EQ(st.t_end, tf);
    kepler_state(e, tf, ref);
    // Measured on the development machine: |dE/E| 6e-14, 1.5e-14, 3.6e-14 and position errors
    // 2.8e-12, 1.8e-12, 3.1e-10 for e = 0, 0.5, 0.9.
    EXPECT_LT(std::fabs((kepler_energy(x) - e0) / e0), 2e-13) << "e = " << e;
    EXPECT_LT(max_abs_diff(x, ref), e < 0.8 ? 2e-11 : 3e-9) << "e = " << e;
    // rhs evaluations: f(t0), the starting-step probe, 12 stages per attempt, f at each accepted
    // point except tf.
    EXPECT_EQ(st.rhs_evaluations, 2 + 12 * (st.steps + st.rejected_steps) + (st.steps - 1));
  }
}

TEST(ErkDriver, BackwardIntegrationReturnsToStart) {
  InclinedStart start;
  auto& [f, x, ws] = start;
  const IntegrationStats fw = sens::integrate_adaptive(f, 6, 6, 0.0, 30.0, x, IntegratorOptions{}, ws);
  ASSERT_EQ(fw.status, IntegrationStatus::success);
  MeshRecorder rec;
  const IntegrationStats bw = sens::integrate_adaptive(f, 6, 6, 30.0, 0.0, x, IntegratorOptions{}, ws, rec);
  ASSERT_EQ(bw.status, IntegrationStatus::success);
  EXPECT_EQ(bw.t_end, 0.0);
  EXPECT_LT(bw.last_step, 0.0);
  for (double hj : rec.h) EXPECT_LT(hj, 0.0);
  EXPECT_TRUE(sens_test::near_rel_lt("x", x, kInclined, 1e-11));
}

TEST(ErkDriver, ZeroLengthIntervalIsNoOp) {
  InclinedStart start;
  auto& [f, x, ws] = start;
  int calls = 0;
  const IntegrationStats st = sens::integrate_adaptive(f, 6, 6, 1.5, 1.5, x, IntegratorOptions{}, ws,
                                                       [&](double, double, const double*, const double*) { ++calls; });
  EXPECT_EQ(st.status, IntegrationStatus::success);
  EXPECT_EQ(st.steps, 0);
  EXPECT_EQ(st.rejected_steps, 0);
  EXPECT_EQ(st.rhs_evaluations, 0);
  EXPECT_EQ(st.t_end, 1.5);
  EXPECT_EQ(calls, 0);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(x[i], kInclined[i]);
}

TEST(ErkDriver, ComplexStepTakesSameStepsAndSameRealPart) {
  TwoBody f;
  const double tf = 25.0;
  double xd[6];
  std::copy(kInclined, kInclined + 6, xd);
  IntegratorWorkspace<double> wsd;
  MeshRecorder rec;
  const IntegrationStats sd = sens::integrate_adaptive(f, 6, 6, 0.0, tf, xd, IntegratorOptions{}, wsd, rec);
  ASSERT_EQ(sd.status, IntegrationStatus::success);

  const double hc = 1e-20;  // complex step on x0[1]
  cplx xc[6];
  for (int i = 0; i < 6; ++i) xc[i] = kInclined[i];
  xc[1] += cplx(0.0, hc);
  IntegratorWorkspace<cplx> wsc;
  std::vector<double> tc;
  const IntegrationStats sc =
      sens::integrate_adaptive(f, 6, 6, 0.0, tf, xc, IntegratorOptions{}, wsc,
                               [&](double tj, double, const cplx*, const cplx*) { tc.push_back(tj); });
  ASSERT_EQ(sc.status, IntegrationStatus::success);
  EXPECT_EQ(sc.steps, sd.steps);
  EXPECT_EQ(sc.rejected_steps, sd.rejected_steps);
  EXPECT_EQ(sc.rhs_evaluations, sd.rhs_evaluations);
  EXPECT_EQ(tc, rec.t);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(xc[i].real(), xd[i]) << i;

  // The imaginary part is d x(tf) / d x0[1] on that mesh: compare with a central difference on
  // the same frozen mesh.
  const double dx = 1e-6;
  std::vector<double> xp(kInclined, kInclined + 6), xm(kInclined, kInclined + 6);
  xp[1] += dx;
  xm[1] -= dx;
  sens::integrate_on_mesh(f, 6, rec.t.data(), rec.h.data(), static_cast<long>(rec.t.size()), xp.data(), wsd);
  sens::integrate_on_mesh(f, 6, rec.t.data(), rec.h.data(), static_cast<long>(rec.t.size()), xm.data(), wsd);
  for (int i = 0; i < 6; ++i) {
    const double cs = xc[i].imag() / hc, cd = (xp[i] - xm[i]) / (2 * dx);
    EXPECT_NEAR(cs, cd, 1e-6 * (1.0 + std::fabs(cs))) << i;
  }
}

TEST(ErkDriver, DualRunTakesSameStepsAndGivesTheStm) {
  // State + STM through Dual<6> seeded with the identity. Step control sees the value parts only,
  // so the mesh and the values are those of the double run, bit for bit.
  using D6 = sens::Dual<6>;
  TwoBody f;
  const double tf = 25.0;
  double xd[6];
  std::copy(kInclined, kInclined + 6, xd);
  IntegratorWorkspace<double> wsd;
  const IntegrationStats sd = sens::integrate_adaptive(f, 6, 6, 0.0, tf, xd, IntegratorOptions{}, wsd);
  ASSERT_EQ(sd.status, IntegrationStatus::success);

  D6 x[6];
  for (int j = 0; j < 6; ++j) x[j] = D6::variable(kInclined[j], j);
  IntegratorWorkspace<D6> ws;
  const IntegrationStats st = sens::integrate_adaptive(f, 6, 6, 0.0, tf, x, IntegratorOptions{}, ws);
  ASSERT_EQ(st.status, IntegrationStatus::success);
  EXPECT_EQ(st.steps, sd.steps);
  EXPECT_EQ(st.rejected_steps, sd.rejected_steps);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(x[i].v, xd[i]) << i;

  // Column 1 of the STM against the complex step on the same problem (both differentiate the same
  // discrete map exactly, up to rounding).
  cplx xc[6];
  for (int i = 0; i < 6; ++i) xc[i] = kInclined[i];
  xc[1] += cplx(0.0, 1e-20);
  IntegratorWorkspace<cplx> wsc;
  ASSERT_EQ(sens::integrate_adaptive(f, 6, 6, 0.0, tf, xc, IntegratorOptions{}, wsc).status,
            IntegrationStatus::success);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(x[i].d[1], xc[i].imag() / 1e-20, 1e-12 * (1.0 + std::fabs(x[i].d[1]))) << i;

  // The two-body flow is symplectic: det(STM) = 1.
  double m[6][6];
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m[i][j] = x[i].d[j];
  double det = 1.0;
  for (int c = 0; c < 6; ++c) {  // Gaussian elimination with partial pivoting
    int p = c;
    for (int r = c + 1; r < 6; ++r)
      if (std::fabs(m[r][c]) > std::fabs(m[p][c])) p = r;
    if (p != c) {
      std::swap(m[p], m[c]);
      det = -det;
    }
    det *= m[c][c];
    for (int r = c + 1; r < 6; ++r) {
      const double q = m[r][c] / m[c][c];
      for (int k = c; k < 6; ++k) m[r][k] -= q * m[c][k];
    }
  }
  EXPECT_NEAR(det, 1.0, 1e-11);  // 1.8e-13 measured
}

TEST(ErkDriver, ObserverSeesContiguousMesh) {
  InclinedStart start;
  auto& [f, x, ws] = start;
  const double t0 = 0.25, tf = 17.0;
  std::vector<double> t, h;
  std::vector<double> prev_end(6);
  bool states_chain = true;
  const IntegrationStats st = sens::integrate_adaptive(f, 6, 6, t0, tf, x, IntegratorOptions{}, ws,
                                                       [&](double tj, double hj, const double* xj, const double* xj1) {
                                                         if (!t.empty())
                                                           for (int i = 0; i < 6; ++i)
                                                             states_chain = states_chain && xj[i] == prev_end[i];
                                                         else
                                                           for (int i = 0; i < 6; ++i)
                                                             states_chain = states_chain && xj[i] == kInclined[i];
                                                         std::copy(xj1, xj1 + 6, prev_end.begin());
                                                         t.push_back(tj);
                                                         h.push_back(hj);
                                                       });
  ASSERT_EQ(st.status, IntegrationStatus::success);
  ASSERT_EQ(static_cast<long>(t.size()), st.steps);
  EXPECT_TRUE(states_chain);
  EXPECT_EQ(t.front(), t0);
  for (std::size_t j = 0; j + 1 < t.size(); ++j) {
    EXPECT_GT(h[j], 0.0);
    EXPECT_NEAR(t[j + 1], t[j] + h[j], 4 * std::numeric_limits<double>::epsilon() * std::fabs(t[j + 1]));
  }
  EXPECT_EQ(t.back() + h.back(), tf);
  EXPECT_EQ(st.last_step, h.back());
  for (int i = 0; i < 6; ++i) EXPECT_EQ(x[i], prev_end[i]);
}

TEST(ErkDriver, ReplayOnMeshIsBitForBit) {
  InclinedStart start;
  auto& [f, x, ws] = start;
  MeshRecorder rec;
  IntegratorOptions opt;
  opt.rtol = opt.atol = 1e-12;
  const IntegrationStats st = sens::integrate_adaptive(f, 6, 6, 0.0, 40.0, x, opt, ws, rec);
  ASSERT_EQ(st.status, IntegrationStatus::success);
  double y[6];
  std::copy(kInclined, kInclined + 6, y);
  const IntegrationStats rp =
      sens::integrate_on_mesh(f, 6, rec.t.data(), rec.h.data(), static_cast<long>(rec.t.size()), y, ws);
  EXPECT_EQ(rp.status, IntegrationStatus::success);
  EXPECT_EQ(rp.steps, st.steps);
  EXPECT_EQ(rp.t_end, 40.0);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(y[i], x[i]) << i;
}

// The compensated update. On x' = lambda x with small steps (h lambda = 1e-3)
// the stages round at eps |h lambda| and the update x + dx at eps |x|; without compensation that
// last rounding accumulates over the 20000 steps (systematically, the increments all have the
// same sign), with it the result stays within a few eps of the same discrete map computed in
// long double. Dual<1> seeded with dx0 = 1 checks the derivative part, compensated alike.
struct SlowGrowth {  // x' = lambda x
  static constexpr double lambda = 1e-3;
  template <class S>
  void operator()(double, const S* x, S* dx) const {
    dx[0] = lambda * x[0];
  }
};

TEST(ErkDriver, CompensatedUpdateKeepsRoundOffFromAccumulating) {
  constexpr double lambda = SlowGrowth::lambda, h = 1.0;
  constexpr long steps = 20000;
  SlowGrowth f;
  // The same discrete map in long double: stage s has k_s = lambda (x + h sum_l a_sl k_l).
  LD ref = 1.0L;
  for (long j = 0; j < steps; ++j) {
    LD k[13];
    for (int st = 0; st < 13; ++st) {
      LD y = 0.0L;
      for (int l = 0; l < st; ++l) y += LD(T::a[st][l]) * k[l];
      k[st] = LD(lambda) * (ref + LD(h) * y);
    }
    LD inc = 0.0L;
    for (int st = 0; st < 13; ++st) inc += LD(T::b[st]) * k[st];
    ref += LD(h) * inc;
  }
  std::vector<double> t(steps), hs(steps, h);
  for (long j = 0; j < steps; ++j) t[j] = static_cast<double>(j) * h;
  auto rel_error = [&](bool compensated) {
    IntegratorWorkspace<sens::Dual<1>> ws(1);
    sens::Dual<1> x[1];
    x[0].v = 1.0;
    x[0].d[0] = 1.0;
    const auto st = sens::integrate_on_mesh(f, 1, t.data(), hs.data(), steps, x, ws, compensated);
    EXPECT_EQ(st.status, IntegrationStatus::success);
    // d x_N / d x_0 = x_N / x_0 = the same number for this linear map
    return std::max(std::fabs(static_cast<double>((LD(x[0].v) - ref) / ref)),
                    std::fabs(static_cast<double>((LD(x[0].d[0]) - ref) / ref)));
  };
  const double eps = std::numeric_limits<double>::epsilon();
  const double plain = rel_error(false), compensated = rel_error(true);
  std::cout << "[ compensated ] x' = 1e-3 x, 20000 steps: relative error plain " << plain << ", compensated "
            << compensated << "\n";
  EXPECT_LE(compensated, 4 * eps);
  EXPECT_GT(plain, 10 * eps);  // what the compensation removes (measured 51 eps)
}

TEST(ErkDriver, StepControlHonoursMaxStepAndInitialStep) {
  InclinedStart start;
  auto& [f, x, ws] = start;
  IntegratorOptions opt;
  opt.max_step = 0.01;
  opt.initial_step = 0.001;
  MeshRecorder rec;
  const IntegrationStats st = sens::integrate_adaptive(f, 6, 6, 0.0, 1.0, x, opt, ws, rec);
  ASSERT_EQ(st.status, IntegrationStatus::success);
  EXPECT_EQ(rec.h.front(), 0.001);
  for (double hj : rec.h) EXPECT_LE(hj, 0.01 * 1.01);
  EXPECT_GE(st.steps, 100);
}

TEST(ErkDriver, PureRelativeToleranceWithExactZeroComponents) {
  // atol = 0 on a planar orbit: z and vz stay exactly 0, so their scale is 0; they must neither
  // poison the starting step nor the error norm.
  TwoBody f;
  double x[6], ref[6];
  kepler_state(0.3, 0.0, x);
  IntegratorWorkspace<double> ws;
  IntegratorOptions opt;
  opt.atol = 0.0;
  opt.rtol = 1e-12;
  const IntegrationStats st = sens::integrate_adaptive(f, 6, 6, 0.0, 2.0 * pi, x, opt, ws);
  ASSERT_EQ(st.status, IntegrationStatus::success);
  kepler_state(0.3, 2.0 * pi, ref);
  EXPECT_LT(max_abs_diff(x, ref), 1e-10);
  EXPECT_EQ(x[2], 0.0);
}

// ---------------------------------------------------------------------------------------------
// Failures.

TEST(ErkDriver, NanAfterT1ReportsNonFinite) {
  // y' = -y, but the rhs returns NaN for t > 1. Steps that cross t = 1 see a NaN stage and are
  // rejected with fac_min; the accepted points approach t = 1 from below until the step size
  // underflows, which is reported as non_finite because the last rejection was a NaN. t_end is the
  // last accepted time, just below 1, and x is the (finite, accurate) state there.
  auto f = [](double t, const double* y, double* d) {
    d[0] = t > 1.0 ? std::numeric_limits<double>::quiet_NaN() : -y[0];
  };
  double y = 1.0;
  IntegratorWorkspace<double> ws;
  const IntegrationStats st = sens::integrate_adaptive(f, 1, 1, 0.0, 2.0, &y, IntegratorOptions{}, ws);
  EXPECT_EQ(st.status, IntegrationStatus::non_finite);
  EXPECT_LE(st.t_end, 1.0);
  EXPECT_GT(st.t_end, 1.0 - 1e-12);
  EXPECT_GT(st.rejected_steps, 0);
  EXPECT_NEAR(y, std::exp(-st.t_end), 1e-14);
}

TEST(ErkDriver, NanAtStartReportsNonFinite) {
  auto f = [](double, const double* y, double* d) { d[0] = std::sqrt(y[0]); };  // NaN for y < 0
  double y = -1.0;
  IntegratorWorkspace<double> ws;
  const IntegrationStats st = sens::integrate_adaptive(f, 1, 1, 3.0, 4.0, &y, IntegratorOptions{}, ws);
  EXPECT_EQ(st.status, IntegrationStatus::non_finite);
  EXPECT_EQ(st.t_end, 3.0);
  EXPECT_EQ(st.steps, 0);
  EXPECT_EQ(y, -1.0);
}

TEST(ErkDriver, NonFiniteStageFailsTheStep) {
  auto f = [](double t, const double* y, double* d) {
    d[0] = t > 0.5 ? std::numeric_limits<double>::infinity() : y[0];
  };
  IntegratorWorkspace<double> ws(1);
  const double y0 = 1.0;
  double y1 = 0.0, err = 0.0;
  EXPECT_FALSE(sens::do_step(f, 1, 0.0, 1.0, &y0, &y1, 1, IntegratorOptions{}, &err, ws));
  EXPECT_TRUE(std::isnan(err));
  EXPECT_TRUE(sens::do_step(f, 1, 0.0, 0.25, &y0, &y1, 1, IntegratorOptions{}, &err, ws));
  EXPECT_TRUE(std::isfinite(err));
}

TEST(ErkDriver, BlowUpReportsUnderflowNearSingularity) {
  // y' = y^2, y(0) = 1 blows up at t = 1. The state stays finite (y ~ 1 / (1 - t) < 1e16), so the
  // controller shrinks the step until it underflows the rounding floor 16 eps |t|.
  auto f = [](double, const double* y, double* d) { d[0] = y[0] * y[0]; };
  double y = 1.0;
  IntegratorWorkspace<double> ws;
  const IntegrationStats st = sens::integrate_adaptive(f, 1, 1, 0.0, 2.0, &y, IntegratorOptions{}, ws);
  EXPECT_EQ(st.status, IntegrationStatus::step_size_underflow);
  EXPECT_LT(st.t_end, 1.0);
  EXPECT_GT(st.t_end, 1.0 - 1e-6);
  // 1 - t_end ~ 1e-13 carries only 3 digits, so compare 1/y with it in absolute terms.
  EXPECT_NEAR(1.0 / y, 1.0 - st.t_end, 1e-14);
}

TEST(ErkDriver, MinStepReportsUnderflow) {
  auto f = [](double, const double* y, double* d) { d[0] = y[0] * y[0]; };
  double y = 1.0;
  IntegratorWorkspace<double> ws;
  IntegratorOptions opt;
  opt.min_step = 1e-4;
  const IntegrationStats st = sens::integrate_adaptive(f, 1, 1, 0.0, 2.0, &y, opt, ws);
  EXPECT_EQ(st.status, IntegrationStatus::step_size_underflow);
  EXPECT_LT(st.t_end, 1.0);
  EXPECT_GT(st.t_end, 0.99);
}

TEST(ErkDriver, MaxStepsReportsTooManySteps) {
  InclinedStart start;
  auto& [f, x, ws] = start;
  IntegratorOptions opt;
  opt.max_steps = 10;
  MeshRecorder rec;
  const IntegrationStats st = sens::integrate_adaptive(f, 6, 6, 0.0, 100.0, x, opt, ws, rec);
  EXPECT_EQ(st.status, IntegrationStatus::too_many_steps);
  EXPECT_EQ(st.steps + st.rejected_steps, 10);
  ASSERT_EQ(static_cast<long>(rec.t.size()), st.steps);
  EXPECT_EQ(st.t_end, rec.t.back() + rec.h.back());
  EXPECT_LT(st.t_end, 100.0);
}

// The one rule of check_integrator_options, through the host driver: each bad value is an
// Error(invalid_input) naming it; a pure relative or a pure absolute tolerance is allowed.
TEST(ErkDriver, InvalidArgumentsThrowNamingTheValue) {
  TwoBody f;
  double x[6] = {1, 0, 0, 0, 1, 0};
  IntegratorWorkspace<double> ws;
  auto message = [&](int n_err, const IntegratorOptions& opt) -> std::string {
    try {
      double y[6] = {1, 0, 0, 0, 1, 0};
      (void)sens::integrate_adaptive(f, 6, n_err, 0.0, 1.0, y, opt, ws);
    } catch (const sens::Error& e) {
      EXPECT_EQ(e.kind(), sens::ErrorKind::invalid_input);
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message(7, {}), "n_err must be in the [1, 6] range, but a value of 7 was given");
  IntegratorOptions bad;
  bad.fac_max = 0.5;
  EXPECT_EQ(message(6, bad), "fac_max must be a finite number >= 1, but a value of 0.5 was given");
  bad = IntegratorOptions{};
  bad.rtol = bad.atol = 0.0;
  EXPECT_EQ(message(6, bad), "rtol and atol must not both be 0");
  bad = IntegratorOptions{};
  bad.rtol = -1e-12;
  EXPECT_EQ(message(6, bad),
            "rtol must be a finite number >= 0 (the relative tolerance), but a value of -1e-12 was given");
  bad = IntegratorOptions{};
  bad.atol = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message(6, bad),
            "atol must be a finite number >= 0 (the absolute tolerance), but a value of inf was given");
  IntegratorOptions relative;  // pure relative: allowed
  relative.atol = 0.0;
  relative.rtol = 1e-12;
  EXPECT_EQ(sens::integrate_adaptive(f, 6, 6, 0.0, 1.0, x, relative, ws).status, sens::IntegrationStatus::success);
}

}  // namespace

namespace {

// A NaN in one component's error estimate makes the step's norm NaN, whichever component it is in
// (a later finite ratio used to replace it, so a step of Verner 9(8), whose last stage feeds only
// the estimate, could be accepted with a NaN there).
TEST(ErkStepper, ANanInAnyComponentsEstimateMakesTheNormNan) {
  using sens::Rk87Tableau;
  constexpr int n = 3;
  for (int bad = 0; bad < n; ++bad) {
    double k[Rk87Tableau::stages * n], x[n] = {1.0, 2.0, 3.0}, xn[n] = {1.0, 2.0, 3.0};
    for (int s = 0; s < Rk87Tableau::stages; ++s)
      for (int i = 0; i < n; ++i) k[s * n + i] = 1.0 + 0.1 * s + 0.01 * i;
    k[Rk87Tableau::e_cols[0] * n + bad] = std::numeric_limits<double>::quiet_NaN();
    sens::IntegratorOptions opt;
    const double err = sens::erk::error_norm<Rk87Tableau>(n, n, 0.1, x, xn, k, opt);
    EXPECT_TRUE(std::isnan(err)) << "NaN in component " << bad << ", norm " << err;
  }
}

}  // namespace
