// Both problems solved from the documented cold start at small node counts, checked against
// references that the code under test does not compute:
//  * orbit raising: an indirect solution written here (Pontryagin: state and costate equations by
//    hand, thrust opposite to the primer (lambda_vr, lambda_vt), single shooting on lambda(0)
//    with the RK8(7)13M integrator), and the transversality condition lambda(tf) = dPhi/dx(tf) on
//    the costate estimates;
//  * shuttle: Betts' published optima (Practical Methods for Optimal Control, Example 6.1).
// Also: the discrepancy check falls with the node count (spectral convergence), warm start, and
// IPOPT options are passed through.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <sens/integrator/integrate.hpp>
#include <sens/ocp/problems.hpp>
#include <sens/ocp/solver.hpp>
#include <vector>

#include "ocp_test_models.hpp"
#include "sens_test/compare.hpp"

using namespace sens::ocp;

namespace {

using sens_test::nan_max;  // std::max(worst, NaN) would keep `worst`

constexpr double kThrust = 0.01, kMu = 1.0, kTf = 20.0;

// y = (r, theta, v_r, v_t, l_r, l_theta, l_vr, l_vt); H = l . f, minimised over delta.
void pontryagin_rhs(const double* y, double* dy) {
  const double r = y[0], vr = y[2], vt = y[3], lr = y[4], lth = y[5], lvr = y[6], lvt = y[7];
  const double nl = std::hypot(lvr, lvt);
  const double sd = -lvr / nl, cd = -lvt / nl;
  dy[0] = vr;
  dy[1] = vt / r;
  dy[2] = vt * vt / r - kMu / (r * r) + kThrust * sd;
  dy[3] = -vr * vt / r + kThrust * cd;
  dy[4] = lth * vt / (r * r) + lvr * (vt * vt / (r * r) - 2.0 * kMu / (r * r * r)) - lvt * vr * vt / (r * r);
  dy[5] = 0.0;
  dy[6] = -lr + lvt * vt / r;
  dy[7] = -lth / r - 2.0 * lvr * vt / r + lvt * vr / r;
}

// Final state/costate from lambda(0) = (l_r, 0, l_vr, l_vt).
std::array<double, 8> shoot(const std::array<double, 3>& l0) {
  std::array<double, 8> y = {1.0, 0.0, 0.0, 1.0, l0[0], 0.0, l0[1], l0[2]};
  auto f = [](double, const double* x, double* dx) { pontryagin_rhs(x, dx); };
  sens::IntegratorOptions opt;
  opt.rtol = opt.atol = 1e-13;
  sens::IntegratorWorkspace<double> ws(8);
  const auto st = sens::integrate_adaptive(f, 8, 8, 0.0, kTf, y.data(), opt, ws);
  EXPECT_EQ(st.status, sens::IntegrationStatus::success);
  return y;
}

// Transversality for Phi = mu/r - (v_r^2 + v_t^2)/2: l_r = -mu/r^2, l_vr = -v_r, l_vt = -v_t.
std::array<double, 3> residual(const std::array<double, 3>& l0) {
  const auto y = shoot(l0);
  return {y[4] + kMu / (y[0] * y[0]), y[6] + y[2], y[7] + y[3]};
}

// Newton on the 3 x 3 shooting equations (forward-difference Jacobian, Cramer's rule).
std::array<double, 3> indirect_solution(std::array<double, 3> l0) {
  for (int it = 0; it < 30; ++it) {
    const auto F = residual(l0);
    if (std::max({std::fabs(F[0]), std::fabs(F[1]), std::fabs(F[2])}) < 1e-12) break;
    double J[3][3];
    for (int k = 0; k < 3; ++k) {
      auto lp = l0;
      lp[k] += 1e-7;
      const auto Fp = residual(lp);
      for (int i = 0; i < 3; ++i) J[i][k] = (Fp[i] - F[i]) / 1e-7;
    }
    auto det = [](double M[3][3]) {
      return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
             M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    };
    const double D = det(J);
    for (int k = 0; k < 3; ++k) {
      double M[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) M[i][j] = j == k ? -F[i] : J[i][j];
      l0[k] += det(M) / D;
    }
  }
  return l0;
}

// A shuttle solution at 40 nodes from the cold start against Betts' optimum (Practical Methods for
// Optimal Control, Example 6.1): the cross range in degrees and the final time in seconds.
void expect_matches_betts(const OcpSolution& sol, double cross_range_deg, double tf) {
  EXPECT_NEAR(sol.objective, cross_range_deg, 0.02);
  EXPECT_NEAR(sol.tf, tf, 5.0);
  EXPECT_LE(sol.iterations, 60);
}

}  // namespace

TEST(OrbitRaising, DirectSolutionAgreesWithAnIndirectOne) {
  const auto problem = orbit_raising_problem(ocp_test::orbit_raising_dynamics());
  const OcpSolution sol = solve(problem, 40);
  ASSERT_TRUE(sol.converged) << sol.status;
  EXPECT_LE(sol.iterations, 30);
  // The costate estimate at t0 only seeds the shooting; its converged root is independent of it.
  const auto l0 = indirect_solution({sol.costates[0], sol.costates[2], sol.costates[3]});
  ASSERT_LT(std::fabs(residual(l0)[0]) + std::fabs(residual(l0)[1]) + std::fabs(residual(l0)[2]), 1e-10);
  const auto y = shoot(l0);
  const double energy = 0.5 * (y[2] * y[2] + y[3] * y[3]) - kMu / y[0];
  EXPECT_NEAR(sol.objective, energy, 1e-8);
  EXPECT_NEAR(sol.tf, kTf, 0.0);
  // Costate estimates: transversality at tf and the indirect costate at t0.
  const int n = sol.nodes;
  const double* xf = &sol.states[4 * n];
  const double* lf = &sol.costates[4 * n];
  EXPECT_NEAR(lf[0], -kMu / (xf[0] * xf[0]), 1e-6);
  EXPECT_NEAR(lf[1], 0.0, 1e-6);
  EXPECT_NEAR(lf[2], -xf[2], 1e-6);
  EXPECT_NEAR(lf[3], -xf[3], 1e-6);
  EXPECT_NEAR(sol.costates[0], l0[0], 1e-4);
  EXPECT_NEAR(sol.costates[2], l0[1], 1e-4);
  EXPECT_NEAR(sol.costates[3], l0[2], 1e-4);
  // Optimal control along the primer vector, at every collocation node.
  for (int i = 1; i <= n; ++i) {
    const double* l = &sol.costates[4 * i];
    const double delta = std::atan2(-l[2], -l[3]);
    EXPECT_NEAR(sol.controls[i], delta, 1e-5) << "node " << i;
  }
}

TEST(OrbitRaising, DiscrepancyFallsWithTheNodeCount) {
  const auto problem = orbit_raising_problem(ocp_test::orbit_raising_dynamics());
  double previous = 1e300;
  for (int n : {8, 16, 32}) {
    const OcpSolution sol = solve(problem, n);
    ASSERT_TRUE(sol.converged) << sol.status;
    const Discrepancy d = discrepancy(problem, sol);
    ASSERT_TRUE(d.ok) << d.message;
    EXPECT_LT(d.max[0], 0.2 * previous) << "n = " << n;
    previous = d.max[0];
  }
  EXPECT_LT(previous, 1e-7);
}

TEST(OrbitRaising, WarmStartFromACoarserSolution) {
  const auto problem = orbit_raising_problem(ocp_test::orbit_raising_dynamics());
  const OcpSolution coarse = solve(problem, 16);
  ASSERT_TRUE(coarse.converged);
  SolveOptions o;
  o.warm_start = &coarse;
  const OcpSolution fine = solve(problem, 40, o);
  ASSERT_TRUE(fine.converged) << fine.status;
  EXPECT_NEAR(fine.objective, coarse.objective, 1e-5);
  // The interpolated start already satisfies the dynamics closely: a handful of iterations.
  EXPECT_LE(fine.iterations, 10);
}

// The multipliers carried by a warm start are the coarse solution's continuous multipliers (the
// costate -Lambda_i / w_i) re-sampled at the new nodes and multiplied by the new quadrature weights:
// the interpolated defect multipliers, divided by the new weights, must be close to the costates
// the fine solve converges to (interpolating the raw Lambda_i instead would be ~3 times off at
// 20 -> 60 nodes), and onto the same nodes the warm start must return the multipliers exactly.
TEST(OrbitRaising, WarmStartMultipliersAreWeightNormalised) {
  const auto problem = orbit_raising_problem(ocp_test::orbit_raising_dynamics());
  const OcpSolution coarse = solve(problem, 20);
  ASSERT_TRUE(coarse.converged);
  ASSERT_TRUE(coarse.has_multipliers(0));
  SolveOptions o;
  o.warm_start = &coarse;
  const OcpSolution fine = solve(problem, 60, o);
  ASSERT_TRUE(fine.converged) << fine.status;
  const Transcription tr(problem, 60);
  const WarmStartIterate it = warm_start_iterate(tr, coarse);
  ASSERT_TRUE(it.has_multipliers());
  double worst = 0.0, scale = 0.0;
  for (int i = 1; i <= 60; ++i)
    for (int s = 0; s < 4; ++s) {
      const double start = -it.lambda[tr.row_f(i, s)] / tr.radau().weights[i - 1];
      worst = nan_max(worst, std::fabs(start - fine.costates[i * 4 + s]));
      scale = nan_max(scale, std::fabs(fine.costates[i * 4 + s]));
    }
  EXPECT_LT(worst, 1e-3 * scale);
  // Same node count: the multipliers come back unchanged.
  const Transcription same(problem, 20);
  const WarmStartIterate back = warm_start_iterate(same, coarse);
  for (int i = 1; i <= 20; ++i)
    for (int s = 0; s < 4; ++s)
      EXPECT_NEAR(-back.lambda[same.row_f(i, s)] / same.radau().weights[i - 1], coarse.costates[i * 4 + s],
                  1e-12 * scale);
  // Without the multipliers only the primal point is returned.
  EXPECT_FALSE(warm_start_iterate(tr, coarse, false).has_multipliers());
}

// A primal-dual warm start (multipliers interpolated, warm_start_init_point) converges in far fewer
// iterations than a primal-only one and a cold start: shuttle with the heating limit active,
// 40 nodes -> 120 (measured: 8 iterations primal-dual, 17 primal only, 36 cold).
TEST(Shuttle, PrimalDualWarmStartNeedsFewIterations) {
  const auto problem = shuttle_problem(ocp_test::shuttle_dynamics(), true);
  const OcpSolution coarse = solve(problem, 40);
  ASSERT_TRUE(coarse.converged) << coarse.status;
  SolveOptions o;
  o.warm_start = &coarse;
  const OcpSolution dual = solve(problem, 120, o);
  o.warm_start_multipliers = false;
  const OcpSolution primal = solve(problem, 120, o);
  ASSERT_TRUE(dual.converged) << dual.status;
  ASSERT_TRUE(primal.converged) << primal.status;
  EXPECT_NEAR(dual.objective, primal.objective, 1e-6);
  EXPECT_NEAR(dual.objective, 30.6255, 0.02);
  EXPECT_LE(dual.iterations, 12);
  EXPECT_LE(dual.iterations + 5, primal.iterations);
}

TEST(OrbitRaising, QuasiNewtonAndEverySchemeReachTheSameOptimum) {
  const auto problem = orbit_raising_problem(ocp_test::orbit_raising_dynamics());
  const OcpSolution ref = solve(problem, 20);
  ASSERT_TRUE(ref.converged);
  for (auto scheme : {JacobianScheme::cd3, JacobianScheme::cd5, JacobianScheme::cd7, JacobianScheme::complex_step,
                      JacobianScheme::dual}) {
    SolveOptions o;
    o.jacobian = scheme;
    o.hessian = HessianMode::lbfgs;
    const OcpSolution s = solve(problem, 20, o);
    ASSERT_TRUE(s.converged) << to_string(scheme) << ": " << s.status;
    EXPECT_NEAR(s.objective, ref.objective, 1e-7) << to_string(scheme);
  }
}

TEST(OrbitRaising, IpoptOptionsPassThroughAndNonConvergenceIsReported) {
  const auto problem = orbit_raising_problem(ocp_test::orbit_raising_dynamics());
  SolveOptions o;
  o.ipopt = {{"max_iter", "2"}};
  const OcpSolution s = solve(problem, 20, o);
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.status, "maximum number of iterations exceeded");
  o.ipopt = {{"no_such_option", "1"}};
  EXPECT_THROW((void)solve(problem, 20, o), sens::Error);
}

TEST(Shuttle, MaximumCrossRangeWithHeatingLimitMatchesBetts) {
  const auto problem = shuttle_problem(ocp_test::shuttle_dynamics(), true);
  const OcpSolution sol = solve(problem, 40);
  ASSERT_TRUE(sol.converged) << sol.status;
  expect_matches_betts(sol, 30.6255, 2198.67);
  // the heating limit is respected at the nodes (to IPOPT's constraint tolerance)
  double qmax = 0.0;
  std::vector<double> y(problem.dynamics->output_dim());
  for (int i = 1; i <= sol.nodes; ++i) {
    problem.dynamics->outputs(sol.t[i], &sol.states[6 * i], &sol.controls[2 * i], problem.params.data(), y.data());
    qmax = nan_max(qmax, y[0]);
  }
  EXPECT_LT(qmax, 70.0 + 1e-6);
  EXPECT_GT(qmax, 69.0);  // and active
}

TEST(Shuttle, MaximumCrossRangeWithoutHeatingLimitMatchesBetts) {
  const OcpSolution sol = solve(shuttle_problem(ocp_test::shuttle_dynamics(), false), 40);
  ASSERT_TRUE(sol.converged) << sol.status;
  expect_matches_betts(sol, 34.1412, 2008.59);
}
