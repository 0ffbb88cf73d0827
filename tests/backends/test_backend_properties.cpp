// Properties of the individual derivative methods: the convergence orders of the central
// differences, the step independence of the complex step, hyper-dual pairs = vector, hyper-dual =
// dual over many revolutions, and control sensitivities against a perturbed re-propagation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "backend_cases.hpp"

namespace {

using namespace sens_test;

std::string fmt_step(double h) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", h);
  return buf;
}

// Least-squares slope of log(err) against log(h).
double loglog_slope(const std::vector<double>& h, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(h.size());
  for (std::size_t i = 0; i < h.size(); ++i) {
    const double x = std::log(h[i]), y = std::log(err[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// ---- finite differences: convergence order ---------------------------------------------------

struct OrderCase {
  int stencil;
  double h_max;    // the largest relative step of the fit
  int points = 4;  // h_max, h_max / 2, ...
};

// (gtest would print the struct's bytes, padding included.)
void PrintTo(const OrderCase& oc, std::ostream* os) {
  *os << "CD" << oc.stencil << ", h_max " << oc.h_max << ", " << oc.points << " points";
}

// The log-log slope of CDp's error against the exact derivative of the same discrete map, on the
// frozen mesh, for a short propagation (a tenth of the seed orbit), over oc.points halvings of h:
// order 1 the STM against `dual`, order 2 the STT against `hyperdual`. It must be p - 1.
void expect_convergence_order(const OrderCase& oc, int order) {
  const ModelCase mc = model_case("two_body");
  const double tf = 0.1 * seed_period();
  const sens::Result exact = run(mc, order == 1 ? "dual" : "hyperdual", {}, order, false, tf);
  std::vector<double> hs, errs;
  for (int s = 0; s < oc.points; ++s) {
    const double h = oc.h_max / std::pow(2.0, s);
    const sens::Result r = run(mc, "finite-difference",
                               {{"stencil", std::to_string(oc.stencil)}, {"step", fmt_step(h)}}, order, false, tf);
    hs.push_back(h);
    errs.push_back(order == 1 ? max_rel_diff(r.stm, exact.stm) : max_rel_diff(r.stt, exact.stt));
  }
  const double slope = loglog_slope(hs, errs);
  std::printf("[fd-order] %sCD%d:", order == 1 ? "" : "STT ", oc.stencil);
  for (std::size_t i = 0; i < hs.size(); ++i) std::printf("  h %.3g err %.2e", hs[i], errs[i]);
  std::printf("  -> slope %.2f (expected %d)\n", slope, oc.stencil - 1);
  EXPECT_NEAR(slope, oc.stencil - 1, 0.3);
}

class FiniteDifferenceOrder : public ::testing::TestWithParam<OrderCase> {};

// The STM error falls as h^(p-1) in the truncation regime: the fitted slope over four halvings of
// h is p - 1 = 2, 4, 6 (measured 2.00, 3.99, 5.99).
TEST_P(FiniteDifferenceOrder, StmErrorFallsAsHToTheStencilOrder) { expect_convergence_order(GetParam(), 1); }

INSTANTIATE_TEST_SUITE_P(Stencils, FiniteDifferenceOrder,
                         ::testing::Values(OrderCase{3, 1e-3}, OrderCase{5, 1e-2}, OrderCase{7, 4e-2}),
                         [](const auto& tp) { return "CD" + std::to_string(tp.param.stencil); });

// The same for the STT (second derivatives: pure and mixed central stencils, error O(h^(p-1)) as
// well), over steps where truncation dominates rounding (eps / h^2). Measured on this machine: CD3
// 1.98e-05 at h = 4e-3, slope 2.00; CD5 2.00e-06 at 2e-2, slope ~4.0 above h = 5e-3 (rounding
// floor ~1e-9 below); CD7 1.19e-05 at 6.4e-2, slope 6.0 down to 1.6e-2.
class FiniteDifferenceSttOrder : public ::testing::TestWithParam<OrderCase> {};

TEST_P(FiniteDifferenceSttOrder, SttErrorFallsAsHToTheStencilOrder) { expect_convergence_order(GetParam(), 2); }

INSTANTIATE_TEST_SUITE_P(Stencils, FiniteDifferenceSttOrder,
                         ::testing::Values(OrderCase{3, 4e-3}, OrderCase{5, 4e-2}, OrderCase{7, 6.4e-2, 3}),
                         [](const auto& tp) { return "CD" + std::to_string(tp.param.stencil); });

// The same, printed over the whole range of steps: the V-shaped curves of the dual-number paper
// (truncation error falling as h^(p-1), rounding error growing as eps / h). Asserts only that the
// best step of each stencil beats the error at both ends of the range.
TEST(FiniteDifferenceScan, ErrorCurvesAreVShaped) {
  const ModelCase mc = model_case("two_body");
  const double tf = 0.1 * seed_period();
  const sens::Result exact = run(mc, "dual", {}, 1, false, tf);
  for (int stencil : {3, 5, 7}) {
    std::printf("[fd-scan] CD%d:", stencil);
    std::vector<double> errs;
    for (double h = 1e-1; h > 1e-13; h /= 10) {
      const sens::Result r =
          run(mc, "finite-difference", {{"stencil", std::to_string(stencil)}, {"step", fmt_step(h)}}, 1, false, tf);
      errs.push_back(max_rel_diff(r.stm, exact.stm));
      std::printf(" %.0e:%.1e", h, errs.back());
    }
    std::printf("\n");
    // A NaN (or a missing STM) at a middle step would not be seen by min_element.
    for (double e : errs) EXPECT_TRUE(std::isfinite(e)) << "CD" << stencil << ": error " << e;
    const double best = *std::min_element(errs.begin(), errs.end());
    EXPECT_LT(best, 1e-3 * errs.front()) << "CD" << stencil;
    EXPECT_LT(best, 1e-3 * errs.back()) << "CD" << stencil;
  }
}

// ---- complex step ------------------------------------------------------------------------------

// The complex step has no subtractive cancellation: from h = 1e-8 down to 1e-100 its STM stays
// within 1e-12 of `dual` (one revolution of the seed orbit), while CD5 at small steps is ruined by
// rounding (error ~ eps / h).
TEST(ComplexStep, StaysAccurateToTinyStepsWhileCd5Degrades) {
  const ModelCase mc = model_case("two_body");
  const sens::Result exact = run(mc, "dual", {}, 1);
  for (double h : {1e-8, 1e-12, 1e-20, 1e-30, 1e-50, 1e-100}) {
    const sens::Result cs = run(mc, "complex-step", {{"step", fmt_step(h)}}, 1);
    const double e = max_rel_diff(cs.stm, exact.stm);
    std::printf("[complex-step] h %.0e: stm error vs dual %.2e\n", h, e);
    EXPECT_TRUE(near_rel_lt("complex-step stm", cs.stm, exact.stm, 1e-12)) << "h = " << h;
  }
  double cd5_small = 0.0;
  for (double h : {1e-3, 1e-6, 1e-9, 1e-11}) {
    const sens::Result fd = run(mc, "finite-difference", {{"stencil", "5"}, {"step", fmt_step(h)}}, 1);
    // An empty or non-finite STM would make the error below infinite or NaN, not large.
    EXPECT_TRUE(sized_and_finite("CD5 stm", fd.stm, exact.stm.size())) << "h = " << h;
    const double e = max_rel_diff(fd.stm, exact.stm);
    std::printf("[complex-step] CD5 h %.0e: stm error vs dual %.2e\n", h, e);
    cd5_small = e;
  }
  EXPECT_GT(cd5_small, 1e-7) << "CD5 at h = 1e-11 should be dominated by rounding";
}

// ---- hyper-dual ----------------------------------------------------------------------------------

// mode=pairs (the four-part number, one run per (j, k)) and mode=vector (one HyperDual<n> run)
// compute the same derivatives of the same discrete map with the same floating-point operations
// (tests/core/test_scalar_agreement.cpp): they agree bit for bit.
TEST(HyperDual, PairsEqualsVector) {
  for (const std::string& model : model_names()) {
    const ModelCase mc = model_case(model);
    const sens::Result v = run(mc, "hyperdual", {{"mode", "vector"}}, 2);
    const sens::Result p = run(mc, "hyperdual", {{"mode", "pairs"}}, 2);
    const double es = max_rel_diff(p.stm, v.stm), et = max_rel_diff(p.stt, v.stt),
                 eu = max_rel_diff(p.dxf_du, v.dxf_du);
    std::printf("[hyperdual] pairs vs vector %-16s stm %.2e  stt %.2e  dxf_du %.2e\n", model.c_str(), es, et, eu);
    EXPECT_EQ(p.xf, v.xf) << model;
    EXPECT_TRUE(near_rel("stm", p.stm, v.stm, 0.0)) << model;
    // 1.3e-17 .. 3.4e-14 before HyperPair's e12 followed HyperDual's order
    EXPECT_TRUE(near_rel("stt", p.stt, v.stt, 0.0)) << model;
    const int n = mc.dynamics->state_dim(), m = mc.dynamics->control_dim();
    ASSERT_EQ(v.dxf_du.size(), static_cast<std::size_t>(n * m)) << model;
    if (m > 0) {
      EXPECT_TRUE(near_rel("dxf_du", p.dxf_du, v.dxf_du, 0.0)) << model;
    } else {
      EXPECT_TRUE(p.dxf_du.empty()) << model;
    }
  }
}

// The gradient part of a hyper-dual propagation is a dual propagation, and HyperDual's gradient
// rules are the same floating-point operations as Dual's (tests/core/test_scalar_agreement.cpp):
// the STMs of `hyperdual`, `dual` and `variational` (orders 1 and 2) are bit-identical even after
// many revolutions of the seed orbit.
class HyperDualVsDual : public ::testing::TestWithParam<int> {};

TEST_P(HyperDualVsDual, StmAgreesAfterManyRevolutions) {
  const int revs = GetParam();
  const ModelCase mc = model_case("two_body");
  const double tf = revs * seed_period();
  const sens::Result d = run(mc, "dual", {}, 1, false, tf);
  const sens::Result h = run(mc, "hyperdual", {}, 1, false, tf);
  const sens::Result v1 = run(mc, "variational", {{"rhs", "directional"}}, 1, false, tf);
  const sens::Result v2 = run(mc, "variational", {{"rhs", "directional"}}, 2, false, tf);
  const double e = max_rel_diff(h.stm, d.stm);
  // Where the difference comes from: variational order 1 evaluates f at Dual points, order 2 at
  // HyperDual points.
  std::printf(
      "[hyperdual] %3d revs: stm hyperdual vs dual %.2e%s; variational o1 vs dual %.2e, o2 vs hyperdual %.2e,"
      " o1 vs o2 %.2e\n",
      revs, e, h.stm == d.stm ? " (bit-identical)" : "", max_rel_diff(v1.stm, d.stm), max_rel_diff(v2.stm, h.stm),
      max_rel_diff(v1.stm, v2.stm));
  EXPECT_EQ(h.xf, d.xf);
  // Before the gradient rules were unified (double / HyperDual differed by one rounding) this was
  // 7.7e-16, 4.1e-13 and 1.5e-12 after 1, 10 and 100 revolutions.
  EXPECT_TRUE(near_rel("stm", h.stm, d.stm, 0.0));
  EXPECT_EQ(h.stm, d.stm);
  EXPECT_EQ(v1.stm, d.stm);
  EXPECT_EQ(v2.stm, h.stm);
}

INSTANTIATE_TEST_SUITE_P(SeedOrbit, HyperDualVsDual, ::testing::Values(1, 10, 100),
                         [](const auto& tp) { return std::to_string(tp.param) + "revs"; });

// ---- control sensitivities ---------------------------------------------------------------------

// dxf/du of every backend that produces it, against a perturbed re-propagation with the plain
// double integrator (adaptive mesh, Richardson-extrapolated central differences in each control,
// error O(h^4) plus the step control's noise ~ tol / h).
class ControlSensitivities : public ::testing::TestWithParam<std::string> {};

TEST_P(ControlSensitivities, MatchPerturbedRepropagation) {
  const ModelCase mc = model_case(GetParam());
  const int n = mc.dynamics->state_dim(), m = mc.dynamics->control_dim();
  ASSERT_GT(m, 0);
  Vec fd(static_cast<std::size_t>(n * m));
  for (int j = 0; j < m; ++j) {
    auto column = [&](double h) {
      Vec up = mc.u, um = mc.u;
      up[j] += h;
      um[j] -= h;
      const Vec xp = integrate_double(*mc.dynamics, mc.x0, up, mc.tf, mc.tol);
      const Vec xm = integrate_double(*mc.dynamics, mc.x0, um, mc.tf, mc.tol);
      Vec c(n);
      for (int i = 0; i < n; ++i) c[i] = (xp[i] - xm[i]) / (2 * h);
      return c;
    };
    const double h = 1e-3;
    const Vec c1 = column(h), c2 = column(h / 2);
    for (int i = 0; i < n; ++i) fd[i * m + j] = (4 * c2[i] - c1[i]) / 3;
  }
  struct Run {
    std::string label, backend;
    Options options;
    int order;
  };
  const std::vector<Run> runs = {{"variational", "variational", {}, 1},
                                 {"variational explicit", "variational", {{"rhs", "explicit"}}, 2},
                                 {"dual", "dual", {}, 1},
                                 {"hyperdual vector", "hyperdual", {}, 2},
                                 {"hyperdual pairs", "hyperdual", {{"mode", "pairs"}}, 2},
                                 {"finite-difference", "finite-difference", {}, 1},
                                 {"complex-step", "complex-step", {}, 1}};
  // The reference's own error dominates (every exact backend measures the same difference):
  // orbit_raising 1.1e-10, shuttle_reentry 6.6e-12 (CD5 2.0e-11).
  const double tol = GetParam() == "orbit_raising" ? 1e-9 : 2e-10;
  for (const Run& rr : runs) {
    const sens::Result r = run(mc, rr.backend, rr.options, rr.order);
    const double e = max_rel_diff(r.dxf_du, fd);
    std::printf("[controls] %-16s %-22s dxf_du vs perturbed re-propagation %.2e\n", GetParam().c_str(),
                rr.label.c_str(), e);
    EXPECT_TRUE(near_rel("dxf_du", r.dxf_du, fd, tol)) << rr.label;
  }
}

INSTANTIATE_TEST_SUITE_P(ModelsWithControls, ControlSensitivities,
                         ::testing::Values("orbit_raising", "shuttle_reentry"),
                         [](const auto& tp) { return tp.param; });

}  // namespace
