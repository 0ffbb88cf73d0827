// The two-body STM and STT of `variational` against an analytic reference derived independently of
// the engine's integrator: the Kepler map x0 -> x(t) in closed form (Lagrange f and g functions,
// Kepler's equation in the eccentric-anomaly difference), written once as a template over the
// scalar. Evaluated at HyperDual<6> seeded with the identity at x0, its gradient parts are the
// exact STM and its Hessian parts the exact STT (the map is analytic, and Newton's method run to
// convergence in hyper-dual arithmetic converges in the derivative parts as well).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sens/scalar/hyper_dual.hpp>
#include <vector>

#include "physics_support.hpp"
#include "sens_test/kepler_reference.hpp"

namespace {

using namespace sens_test;
using HD6 = sens::HyperDual<6>;

// ---- the reference itself --------------------------------------------------------------------

// The closed form reproduces the elements: after a quarter period from periapsis the mean
// anomaly is pi/2, and x(t) must match elements_to_cartesian at the true anomaly that Kepler's
// equation gives there (solved here by plain fixed-point iteration, a different algorithm).
TEST(KeplerReference, MatchesElementsAtAQuarterPeriod) {
  const double e = seed_orbit.e, mean = pi / 2;
  double ecc = mean;
  for (int it = 0; it < 200; ++it) ecc = mean + e * std::sin(ecc);
  const double nu = 2.0 * std::atan(std::sqrt((1 + e) / (1 - e)) * std::tan(ecc / 2));
  sens::OrbitalElements el = seed_elements();
  el.nu = nu;
  const std::array<double, 6> expected = sens::elements_to_cartesian(el, kMu);
  const std::array<double, 6> x = kepler(seed_state_array(), 0.25 * seed_period(), kMu);
  EXPECT_TRUE(near_rel_lt("xf", x, expected, 1e-14));
}

// The hyper-dual derivative parts against central differences of the same closed form in long
// double (first derivatives: Richardson-extrapolated, O(h^4); second: the four-point mixed
// stencil, O(h^2)), off and on whole revolutions. Measured: STM 7.5e-14, 8.8e-14, 1.3e-13 and STT
// 1.2e-8, 5.7e-9, 6.6e-7 (the stencils' error) after 0.3, 1 and 10 revolutions.
TEST(KeplerReference, DerivativesMatchLongDoubleCentralDifferences) {
  const std::array<double, 6> x0 = seed_state_array();
  const long double step[6] = {1e-2L, 1e-2L, 1e-2L, 1e-5L, 1e-5L, 1e-5L};  // km, km/s
  for (double revs : {0.3, 1.0, 10.0}) {
    const double dt = revs * seed_period();
    const KeplerReference ref = kepler_reference(x0, dt);
    // flow(j, sj, k, sk): the long-double Kepler map at x0 + sj h_j e_j + sk h_k e_k.
    auto flow = [&](int j, long double sj, int k, long double sk) {
      std::array<long double, 6> z;
      for (int i = 0; i < 6; ++i) z[i] = x0[i];
      z[j] += sj * step[j];
      z[k] += sk * step[k];
      return kepler(z, dt, kMu);
    };
    Vec stm_fd(36), stt_fd(216);
    for (int j = 0; j < 6; ++j) {
      const auto p1 = flow(j, 1, j, 0), m1 = flow(j, -1, j, 0), p2 = flow(j, 0.5L, j, 0), m2 = flow(j, -0.5L, j, 0);
      for (int i = 0; i < 6; ++i) {
        const long double d1 = (p1[i] - m1[i]) / (2 * step[j]), d2 = (p2[i] - m2[i]) / step[j];
        stm_fd[i * 6 + j] = static_cast<double>((4 * d2 - d1) / 3);
      }
      for (int k = 0; k < 6; ++k) {
        const auto pp = flow(j, 1, k, 1), pm = flow(j, 1, k, -1), mp = flow(j, -1, k, 1), mm = flow(j, -1, k, -1);
        for (int i = 0; i < 6; ++i)
          stt_fd[i * 36 + j * 6 + k] = static_cast<double>((pp[i] - pm[i] - mp[i] + mm[i]) / (4 * step[j] * step[k]));
      }
    }
    const double e1 = max_rel_diff(ref.stm, stm_fd), e2 = max_rel_diff(ref.stt, stt_fd);
    std::printf("[kepler] %4.1f revs: hyper-dual vs long-double central differences: stm %.2e, stt %.2e\n", revs, e1,
                e2);
    EXPECT_TRUE(near_rel_lt("stm", ref.stm, stm_fd, 1e-12)) << revs << " revolutions";
    // the O(h^2) stencil's truncation error
    EXPECT_TRUE(near_rel_lt("stt", ref.stt, stt_fd, 1e-5)) << revs << " revolutions";
  }
}

// The value part is the plain closed form evaluated in double; the long-double evaluation bounds
// the reference's own rounding error: measured 6.3e-15, 6.2e-14, 7.5e-13 after 1, 10, 100
// revolutions (linear in the number of revolutions: the rounding of the period k P), well below
// the integrator's error against it.
TEST(KeplerReference, ValuePartAgreesWithLongDouble) {
  const std::array<double, 6> x0 = seed_state_array();
  std::array<long double, 6> xl;
  for (int i = 0; i < 6; ++i) xl[i] = x0[i];
  for (int revs : {1, 10, 100}) {
    const double dt = revs * seed_period();
    const KeplerReference ref = kepler_reference(x0, dt);
    const std::array<double, 6> xd = kepler(x0, dt, kMu);
    const std::array<long double, 6> xx = kepler(xl, dt, kMu);
    Vec xlong(6);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(ref.xf[i], xd[i]) << "hyper-dual value part differs from the double closed form";
      xlong[i] = static_cast<double>(xx[i]);
    }
    const double e = max_rel_diff(ref.xf, xlong);
    std::printf("[kepler] %3d revs: double vs long-double closed form: xf %.2e\n", revs, e);
    EXPECT_TRUE(near_rel_lt("xf", ref.xf, xlong, 1e-13 * revs));
  }
}

// ---- variational against the reference ---------------------------------------------------------

struct Accuracy {
  int revs;
  double xf, stm, stt;  // asserted bounds on max |a - b| / max |b|
};

class VariationalVsKepler : public ::testing::TestWithParam<Accuracy> {};

TEST_P(VariationalVsKepler, StateStmAndSttAgree) {
  const Accuracy acc = GetParam();
  const std::array<double, 6> x0 = seed_state_array();
  const double dt = acc.revs * seed_period();
  const sens::Result& r = seed_run(acc.revs);
  const KeplerReference ref = kepler_reference(x0, dt);
  ASSERT_EQ(r.xf.size(), 6u);
  ASSERT_EQ(r.stm.size(), 36u);
  ASSERT_EQ(r.stt.size(), 216u);
  const double exf = max_rel_diff(r.xf, ref.xf), estm = max_rel_diff(r.stm, ref.stm),
               estt = max_rel_diff(r.stt, ref.stt);
  std::printf(
      "[kepler] %3d revs (%ld steps): variational vs analytic: xf %.2e  stm %.2e  stt %.2e"
      "  (max|stm| %.3g, max|stt| %.3g)\n",
      acc.revs, r.steps, exf, estm, estt, max_abs(ref.stm), max_abs(ref.stt));
  EXPECT_TRUE(near_rel_lt("xf", r.xf, ref.xf, acc.xf));
  EXPECT_TRUE(near_rel_lt("stm", r.stm, ref.stm, acc.stm));
  EXPECT_TRUE(near_rel_lt("stt", r.stt, ref.stt, acc.stt));
}

// Bounds: the errors measured on this machine (g++ 12, x86-64) times about 5. They grow with the
// number of revolutions as the integrator's phase error does (the secular terms of the STM and
// STT grow like N and N^2); the reference's own rounding error is far smaller (above).
//   revs   xf        stm       stt
//      1   9.0e-14   8.9e-14   8.8e-14
//     10   7.3e-13   3.2e-12   9.4e-12
//    100   2.7e-11   3.2e-10   9.8e-10
INSTANTIATE_TEST_SUITE_P(SeedOrbit, VariationalVsKepler,
                         ::testing::Values(Accuracy{1, 5e-13, 5e-13, 5e-13}, Accuracy{10, 5e-12, 2e-11, 5e-11},
                                           Accuracy{100, 2e-10, 2e-9, 5e-9}),
                         [](const auto& tp) { return std::to_string(tp.param.revs) + "revs"; });

// The difference to the analytic reference is the integrator's error, not the reference's: it
// falls in proportion to the tolerance (10 revolutions; 1e-12 -> 1e-13 -> 1e-14).
TEST(VariationalVsKepler, ErrorFallsWithTheTolerance) {
  const std::array<double, 6> x0 = seed_state_array();
  const double dt = 10 * seed_period();
  const KeplerReference ref = kepler_reference(x0, dt);
  double prev_stm = 0.0, prev_stt = 0.0;
  for (double tol : {1e-12, 1e-13, 1e-14}) {
    const sens::Result r = propagate_variational(seed_state(), dt, 2, tol);
    // The ratios below are only meaningful between complete, finite results.
    ASSERT_TRUE(sized_and_finite("stm", r.stm, ref.stm.size())) << "tol " << tol;
    ASSERT_TRUE(sized_and_finite("stt", r.stt, ref.stt.size())) << "tol " << tol;
    const double estm = max_rel_diff(r.stm, ref.stm), estt = max_rel_diff(r.stt, ref.stt);
    std::printf("[kepler]  10 revs, tol %.0e: stm %.2e  stt %.2e\n", tol, estm, estt);
    if (prev_stm > 0.0) {
      EXPECT_LT(estm, prev_stm / 5) << "tol " << tol;
      EXPECT_LT(estt, prev_stt / 5) << "tol " << tol;
    }
    prev_stm = estm;
    prev_stt = estt;
  }
}

// Verner's 9(8) pair (IntegratorOptions::method) against the same reference: at the same
// tolerance its STM and STT are as accurate as RK8(7)13M's or better, in fewer steps, and its error
// falls with the tolerance too.
TEST(VariationalVsKepler, Verner98AtTheSameToleranceIsAsAccurateInFewerSteps) {
  const std::array<double, 6> x0 = seed_state_array();
  for (int revs : {1, 10}) {
    const double dt = revs * seed_period();
    const KeplerReference ref = kepler_reference(x0, dt);
    const sens::Result& rk = seed_run(revs);
    const sens::Result vr = propagate_variational(seed_state(), dt, 2, 1e-14, {}, sens::Method::verner98);
    ASSERT_TRUE(sized_and_finite("stm", vr.stm, ref.stm.size()));
    ASSERT_TRUE(sized_and_finite("stt", vr.stt, ref.stt.size()));
    const double ek = max_rel_diff(rk.stm, ref.stm), ev = max_rel_diff(vr.stm, ref.stm);
    const double tk = max_rel_diff(rk.stt, ref.stt), tv = max_rel_diff(vr.stt, ref.stt);
    std::printf("[kepler] %3d revs, tol 1e-14: stm rk87 %.2e (%ld steps)  verner98 %.2e (%ld steps); stt %.2e / %.2e\n",
                revs, ek, rk.steps, ev, vr.steps, tk, tv);
    EXPECT_LT(ev, 2 * ek) << revs << " revs";
    EXPECT_LT(tv, 2 * tk) << revs << " revs";
    EXPECT_LT(vr.steps, rk.steps) << revs << " revs";
  }
  const double dt = 10 * seed_period();
  const KeplerReference ref = kepler_reference(x0, dt);
  const double e12 = max_rel_diff(propagate_variational(seed_state(), dt, 1, 1e-12, {}, sens::Method::verner98).stm,
                                  ref.stm),
               e14 = max_rel_diff(propagate_variational(seed_state(), dt, 1, 1e-14, {}, sens::Method::verner98).stm,
                                  ref.stm);
  std::printf("[kepler]  10 revs, verner98: stm %.2e at tol 1e-12, %.2e at 1e-14\n", e12, e14);
  EXPECT_LT(e14, e12 / 10);
}

// Backwards in time: one revolution back from the seed state.
TEST(VariationalVsKepler, BackwardOneRevolution) {
  const std::array<double, 6> x0 = seed_state_array();
  const double dt = -seed_period();
  const sens::Result r = propagate_variational(seed_state(), dt, 2);
  const KeplerReference ref = kepler_reference(x0, dt);
  const double exf = max_rel_diff(r.xf, ref.xf), estm = max_rel_diff(r.stm, ref.stm),
               estt = max_rel_diff(r.stt, ref.stt);
  std::printf("[kepler]  -1 revs: variational vs analytic: xf %.2e  stm %.2e  stt %.2e\n", exf, estm, estt);
  EXPECT_TRUE(near_rel_lt("xf", r.xf, ref.xf, 2e-13));  // measured 1.9e-14, 2.9e-14, 1.1e-14
  EXPECT_TRUE(near_rel_lt("stm", r.stm, ref.stm, 2e-13));
  EXPECT_TRUE(near_rel_lt("stt", r.stt, ref.stt, 2e-13));
}

}  // namespace
