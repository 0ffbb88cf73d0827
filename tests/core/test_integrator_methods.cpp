// Tests of the integration methods beside RK8(7)13M (sens::Method; today Verner's 9(8) pair): every
// order condition of both tableaus (all rooted trees), the observed convergence order of Verner
// 9(8) and of its embedded 8th-order formula on fixed meshes, its error estimate, the adaptive
// driver with the method chosen at run time, and the names of the methods.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sens/error.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens/integrator/methods.hpp>
#include <sens/scalar/dual.hpp>
#include <vector>

#include "integrator_test_models.hpp"
#include "sens_test/compare.hpp"

namespace {

using sens::IntegrationStats;
using sens::IntegrationStatus;
using sens::IntegratorOptions;
using sens::IntegratorWorkspace;
using sens::Method;
using sens::Rk87Tableau;
using sens::Verner98Tableau;
using sens_test::kepler_state;
using sens_test::max_abs_diff;
using sens_test::TwoBody;
using LD = long double;

constexpr double pi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Order conditions over all rooted trees (Butcher): a tree is its list of subtrees; for each
// tree t of order |t| <= p, sum_s b_s Phi_s(t) = 1 / gamma(t), where Phi_s(t) = prod over the
// subtrees u of (sum_j a_sj Phi_j(u)) and gamma(t) = |t| prod gamma(u).

struct Tree {
  std::vector<int> children;  // indices of earlier trees, non-decreasing
  int order = 1;
};

// Every rooted tree up to order max_order, each once (286 of order 9, 486 in all).
std::vector<Tree> rooted_trees(int max_order) {
  std::vector<Tree> trees{Tree{}};
  for (int n = 2; n <= max_order; ++n) {
    const std::size_t known = trees.size();  // every tree of order < n
    std::vector<int> cur;
    // multisets of subtrees (non-decreasing indices) whose orders add up to rem
    auto extend = [&](auto&& self, int rem, std::size_t first) -> void {
      if (rem == 0) {
        trees.push_back(Tree{cur, n});
        return;
      }
      for (std::size_t i = first; i < known; ++i) {
        if (trees[i].order > rem) continue;
        cur.push_back(static_cast<int>(i));
        self(self, rem - trees[i].order, i);
        cur.pop_back();
      }
    };
    extend(extend, n - 1, 0);
  }
  return trees;
}

// The largest |sum_s w_s Phi_s(t) - 1/gamma(t)| over the trees of order `order` (long double).
template <class T>
LD worst_residual(const double* w, const std::vector<Tree>& trees, int order) {
  std::vector<std::vector<LD>> phi(trees.size(), std::vector<LD>(T::stages));
  std::vector<LD> gamma(trees.size());
  LD worst = 0;
  for (std::size_t t = 0; t < trees.size() && trees[t].order <= order; ++t) {
    gamma[t] = trees[t].order;
    for (int s = 0; s < T::stages; ++s) phi[t][s] = 1;
    for (int u : trees[t].children) {
      gamma[t] *= gamma[u];
      for (int s = 0; s < T::stages; ++s) {
        LD au = 0;
        for (int j = 0; j < s; ++j) au += static_cast<LD>(T::a[s][j]) * phi[u][j];
        phi[t][s] *= au;
      }
    }
    if (trees[t].order != order) continue;
    LD sum = 0;
    for (int s = 0; s < T::stages; ++s) sum += static_cast<LD>(w[s]) * phi[t][s];
    worst = std::max(worst, std::fabs(sum - 1 / gamma[t]));
  }
  return worst;
}

TEST(IntegratorMethods, RootedTreesAreCounted) {
  const std::vector<Tree> trees = rooted_trees(9);
  const int expected[10] = {0, 1, 1, 2, 4, 9, 20, 48, 115, 286};  // OEIS A000081
  for (int n = 1; n <= 9; ++n)
    EXPECT_EQ(std::count_if(trees.begin(), trees.end(), [n](const Tree& t) { return t.order == n; }), expected[n]);
}

template <class T>
class TableauOrder : public ::testing::Test {};
using Tableaus = ::testing::Types<Rk87Tableau, Verner98Tableau>;
TYPED_TEST_SUITE(TableauOrder, Tableaus);

// b satisfies every condition up to its order, bhat up to the embedded order, and bhat misses at
// least one of the next order (so the error estimate is O(h^(q+1)), not smaller).
TYPED_TEST(TableauOrder, EveryOrderConditionHolds) {
  using T = TypeParam;
  const std::vector<Tree> trees = rooted_trees(T::order + 1);
  for (int k = 1; k <= T::order; ++k) {
    const double rb = static_cast<double>(worst_residual<T>(T::b, trees, k));
    std::printf("[order] %d stages, trees of order %d: b %.1e", T::stages, k, rb);
    EXPECT_LT(rb, 1e-15) << "b, order " << k;
    if (k <= T::embedded_order) {
      const double rh = static_cast<double>(worst_residual<T>(T::bhat, trees, k));
      std::printf("  bhat %.1e", rh);
      EXPECT_LT(rh, 1e-15) << "bhat, order " << k;
    }
    std::printf("\n");
  }
  EXPECT_GT(static_cast<double>(worst_residual<T>(T::bhat, trees, T::embedded_order + 1)), 1e-8);
  EXPECT_GT(static_cast<double>(worst_residual<T>(T::b, trees, T::order + 1)), 1e-8);
}

TYPED_TEST(TableauOrder, RowSumsEqualNodes) {
  using T = TypeParam;
  for (int s = 0; s < T::stages; ++s) {
    LD sum = 0, abs_sum = 0;
    for (int j = 0; j < T::stages; ++j) {
      sum += T::a[s][j];
      abs_sum += std::fabs(static_cast<LD>(T::a[s][j]));
    }
    EXPECT_NEAR(static_cast<double>(sum), T::c[s], 4 * 2.3e-16 * static_cast<double>(abs_sum)) << "row " << s;
  }
}

TYPED_TEST(TableauOrder, SparsityPatternIsExact) {
  using T = TypeParam;
  for (int s = 0; s < T::stages; ++s) {
    std::vector<bool> listed(T::stages, false);
    for (int q = 0; q < T::a_nnz[s]; ++q) {
      ASSERT_LT(T::a_cols[s][q], s);
      if (q > 0) {
        EXPECT_LT(T::a_cols[s][q - 1], T::a_cols[s][q]);
      }
      listed[T::a_cols[s][q]] = true;
    }
    for (int j = 0; j < T::stages; ++j) EXPECT_EQ(listed[j], T::a[s][j] != 0.0) << s << "," << j;
  }
  auto check = [](const double* w, const int* cols, int nnz) {
    std::vector<bool> listed(T::stages, false);
    for (int q = 0; q < nnz; ++q) listed[cols[q]] = true;
    for (int j = 0; j < T::stages; ++j) EXPECT_EQ(listed[j], w[j] != 0.0) << j;
  };
  check(T::b, T::b_cols, T::b_nnz);
  check(T::bhat, T::bhat_cols, T::bhat_nnz);
  check(T::e, T::e_cols, T::e_nnz);
  for (int j = 0; j < T::stages; ++j) EXPECT_EQ(T::e[j], T::b[j] - T::bhat[j]);
}

// ---------------------------------------------------------------------------------------------
// Convergence order on fixed meshes.

// Verner 9(8) with its embedded 8th-order weights as the propagated solution: the same core
// (erk.hpp is generic over the tableau type) run on the other formula of the pair.
struct Verner98Embedded : Verner98Tableau {
  static constexpr int order = 8;
  static constexpr int embedded_order = 8;
  static constexpr const double* b = Verner98Tableau::bhat;
  static constexpr int b_nnz = Verner98Tableau::bhat_nnz;
  static constexpr const int* b_cols = Verner98Tableau::bhat_cols;
};

// N uniform steps on [t0, t0 + len] with tableau T, straight through the core.
template <class T, class Rhs>
std::vector<double> solve_uniform(Rhs& f, int n, double t0, double len, int N, std::vector<double> x) {
  std::vector<double> t(N), h(N), work(static_cast<std::size_t>(sens::erk::workspace_size<T>(n)));
  for (int j = 0; j < N; ++j) {
    t[j] = t0 + len * j / N;
    h[j] = len / N;
  }
  const IntegrationStats st = sens::erk::integrate_on_mesh<T>(f, n, t.data(), h.data(), N, x.data(), work.data());
  EXPECT_EQ(st.status, IntegrationStatus::success);
  EXPECT_EQ(st.steps, N);
  EXPECT_EQ(st.rhs_evaluations, static_cast<long>(N) * T::stages);
  return x;
}

// The global error of N uniform steps for each N of `meshes`, on the Kepler arc [t0, t0 + len] of
// the e = 0.3 orbit, with tableau T.
template <class T>
std::vector<double> kepler_arc_errors(double t0, double len, const std::vector<int>& meshes) {
  TwoBody f;
  const double e = 0.3;
  std::vector<double> x0(6), ref(6), err;
  kepler_state(e, t0, x0.data());
  kepler_state(e, t0 + len, ref.data());
  for (int N : meshes) err.push_back(max_abs_diff(solve_uniform<T>(f, 6, t0, len, N, x0), ref));
  return err;
}

// The observed orders log(err_i / err_i+1) / log(N_i+1 / N_i) between consecutive meshes must lie
// within 0.5 of `order`, with every error above rounding.
void expect_order(const char* what, const std::vector<int>& meshes, const std::vector<double>& err, double order) {
  std::printf("[order] %s:", what);
  for (std::size_t i = 0; i < err.size(); ++i) std::printf(" N = %d: %.2e", meshes[i], err[i]);
  std::printf("\n[order] %s: slopes", what);
  for (std::size_t i = 0; i + 1 < err.size(); ++i) {
    const double slope = std::log(err[i] / err[i + 1]) / std::log(static_cast<double>(meshes[i + 1]) / meshes[i]);
    std::printf(" %.2f", slope);
    EXPECT_GT(slope, order - 0.5) << what << ", N = " << meshes[i] << " to " << meshes[i + 1];
    EXPECT_LT(slope, order + 0.5) << what << ", N = " << meshes[i] << " to " << meshes[i + 1];
  }
  std::printf("\n");
  EXPECT_GT(err.back(), 1e-14) << what << ": the finest mesh must stay well above rounding";
}

// This pair was built with very small principal error coefficients (Verner's "numerically
// optimal"), so on most problems the next terms hide the h^9 law until the error nears rounding
// (apparent slopes of 10 to 12 on coarse meshes). The problems and meshes below are ones where
// it shows between 1e-9 and 1e-13 (measured slopes in the comments); the order conditions above
// are the complete check.
TEST(Verner98, ConvergenceOrderNonlinearScalarIsNine) {
  // y' = -y^3, y(0) = 1: y = 1 / sqrt(1 + 2 t), on [0, 2]. Slopes 9.26, 9.20, 9.23.
  auto f = [](double, const double* y, double* d) { d[0] = -(y[0] * y[0] * y[0]); };
  const std::vector<int> meshes = {6, 8, 12, 16};
  std::vector<double> err;
  for (int N : meshes)
    err.push_back(std::fabs(solve_uniform<Verner98Tableau>(f, 1, 0.0, 2.0, N, {1.0})[0] - 1.0 / std::sqrt(5.0)));
  expect_order("verner98 y' = -y^3", meshes, err, 9.0);
}

TEST(Verner98, ConvergenceOrderKeplerArcIsNine) {
  // From periapsis, an arc of length 2. Slopes 8.86, 9.22, 9.33.
  const std::vector<int> meshes = {8, 12, 16, 24};
  expect_order("verner98 kepler arc", meshes, kepler_arc_errors<Verner98Tableau>(0.0, 2.0, meshes), 9.0);
}

TEST(Verner98, EmbeddedFormulaConvergesAtOrderEight) {
  // The arc of length 3 centred on apoapsis. Slopes 8.19, 8.16.
  const std::vector<int> meshes = {6, 12, 24};
  expect_order("verner98 embedded kepler arc", meshes, kepler_arc_errors<Verner98Embedded>(pi - 1.5, 3.0, meshes), 8.0);
}

// At the same mesh the 9th-order formula is far more accurate than RK8(7)13M's 8th-order one.
TEST(Verner98, MoreAccurateThanRk87OnTheSameMesh) {
  const double ev = kepler_arc_errors<Verner98Tableau>(pi - 1.5, 3.0, {12})[0],
               er = kepler_arc_errors<Rk87Tableau>(pi - 1.5, 3.0, {12})[0];
  std::printf("[order] kepler arc, 12 steps: verner98 %.2e, rk87 %.2e\n", ev, er);
  EXPECT_LT(ev, er / 3);
}

// ---------------------------------------------------------------------------------------------
// The host driver with the method chosen at run time.

IntegratorOptions verner_options(double tol = 1e-14) {
  IntegratorOptions opt;
  opt.rtol = opt.atol = tol;
  opt.method = Method::verner98;
  return opt;
}

TEST(Verner98, EmbeddedEstimateScalesAsH9) {
  // est = y9 - y8 is the local error of the 8th-order formula: O(h^9).
  TwoBody f;
  IntegratorOptions opt = verner_options();
  opt.rtol = 0.0;
  opt.atol = 1.0;
  IntegratorWorkspace<double> ws(6);
  double x0[6], x1[6];
  kepler_state(0.5, 0.0, x0);
  double est[3];
  const double h[3] = {0.16, 0.08, 0.04};
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(sens::do_step(f, 6, 0.0, h[i], x0, x1, 6, opt, &est[i], ws));
  std::printf("[estimate] verner98: %.2e %.2e %.2e\n", est[0], est[1], est[2]);
  EXPECT_GT(est[2], 1e-15);
  for (int i = 0; i < 2; ++i) {
    EXPECT_GT(std::log2(est[i] / est[i + 1]), 8.5);
    EXPECT_LT(std::log2(est[i] / est[i + 1]), 9.5);
  }
}

TEST(Verner98, AdaptiveKeplerTenRevolutions) {
  TwoBody f;
  for (double e : {0.0, 0.5, 0.9}) {
    double xr[6], xv[6], ref[6];
    kepler_state(e, 0.0, xr);
    std::copy(xr, xr + 6, xv);
    const double tf = 20.0 * pi;
    IntegratorWorkspace<double> ws;
    const IntegrationStats sr = sens::integrate_adaptive(f, 6, 6, 0.0, tf, xr, IntegratorOptions{}, ws);
    const IntegrationStats sv = sens::integrate_adaptive(f, 6, 6, 0.0, tf, xv, verner_options(), ws);
    ASSERT_EQ(sv.status, IntegrationStatus::success) << "e = " << e;
    EXPECT_EQ(sv.t_end, tf);
    // f(t0), the starting step's probe, 15 per attempt, f at each accepted point but the last
    EXPECT_EQ(sv.rhs_evaluations, 2 + 15 * (sv.steps + sv.rejected_steps) + sv.steps - 1);
    kepler_state(e, tf, ref);
    const double er = max_abs_diff(xr, ref), ev = max_abs_diff(xv, ref);
    std::printf("[adaptive] e = %.1f, tol 1e-14: rk87 %ld steps error %.2e, verner98 %ld steps error %.2e\n", e,
                sr.steps, er, sv.steps, ev);
    // Measured: 4.6e-13, 1.1e-11, 1.5e-9 (RK8(7)13M 3.0e-12, 1.1e-12, 2.2e-12) with 596, 757, 1320
    // steps (749, 1201, 2248); at e = 0.9 Verner's error is proportional to the tolerance (1.4e-8,
    // 1.5e-9, 1.9e-10 at 1e-13, 1e-14, 1e-15), RK8(7)13M's is not (4.5e-10, 2.2e-12, 3.0e-11).
    EXPECT_LT(ev, 1e-8) << "e = " << e;
    EXPECT_LT(sv.steps, sr.steps) << "e = " << e;
  }
}

TEST(Verner98, DualRunTakesTheStepsOfTheDoubleRun) {
  // The controller sees real parts only, with either method: a Dual<6> run takes the mesh of the
  // double run, and its value parts are that run's states bit for bit.
  TwoBody f;
  using D6 = sens::Dual<6>;
  double xd[6];
  kepler_state(0.6, 0.0, xd);
  D6 x[6];
  for (int i = 0; i < 6; ++i) {
    x[i] = D6(xd[i]);
    x[i].d[i] = 1.0;
  }
  std::vector<double> td, tx;
  auto rec_d = [&](double t, double, const double*, const double*) { td.push_back(t); };
  auto rec_x = [&](double t, double, const D6*, const D6*) { tx.push_back(t); };
  IntegratorWorkspace<double> wsd;
  IntegratorWorkspace<D6> wsx;
  const double tf = 4 * pi;
  ASSERT_EQ(sens::integrate_adaptive(f, 6, 6, 0.0, tf, xd, verner_options(), wsd, rec_d).status,
            IntegrationStatus::success);
  ASSERT_EQ(sens::integrate_adaptive(f, 6, 6, 0.0, tf, x, verner_options(), wsx, rec_x).status,
            IntegrationStatus::success);
  EXPECT_EQ(td, tx);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(x[i].v, xd[i]);
}

TEST(Verner98, ReplayOnMeshIsBitForBit) {
  TwoBody f;
  double x[6], y[6];
  kepler_state(0.3, 0.0, x);
  std::copy(x, x + 6, y);
  std::vector<double> t, h;
  auto rec = [&](double tj, double hj, const double*, const double*) {
    t.push_back(tj);
    h.push_back(hj);
  };
  IntegratorWorkspace<double> ws;
  ASSERT_EQ(sens::integrate_adaptive(f, 6, 6, 0.0, 10.0, x, verner_options(), ws, rec).status,
            IntegrationStatus::success);
  const IntegrationStats st =
      sens::integrate_on_mesh(f, 6, t.data(), h.data(), static_cast<long>(t.size()), y, ws, true, Method::verner98);
  EXPECT_EQ(st.rhs_evaluations, 16 * static_cast<long>(t.size()));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(x[i], y[i]);
  // On the same mesh, RK8(7)13M gives other bits.
  kepler_state(0.3, 0.0, y);
  sens::integrate_on_mesh(f, 6, t.data(), h.data(), static_cast<long>(t.size()), y, ws, true, Method::rk87);
  EXPECT_NE(max_abs_diff(x, y), 0.0);
}

TEST(IntegratorMethods, NamesRoundTrip) {
  EXPECT_EQ(sens::method_names(), (std::vector<std::string>{"rk87", "verner98"}));
  for (Method m : sens::all_methods) EXPECT_EQ(sens::method_from_string(sens::to_string(m)), m);
  EXPECT_FALSE(sens::method_from_string("rk45").has_value());
  EXPECT_FALSE(sens::method_from_string("").has_value());
  EXPECT_EQ(IntegratorOptions{}.method, Method::rk87);
  EXPECT_EQ(sens::method_names_text(), "rk87, verner98");
}

TEST(IntegratorMethods, WorkspaceFitsEveryMethod) {
  EXPECT_EQ(sens::erk::workspace_size(4), 18 * 4);
  EXPECT_EQ(sens::erk::workspace_size<Verner98Tableau>(4), 21 * 4);
  EXPECT_EQ(sens::erk::max_workspace_size(4), 21 * 4);
  IntegratorWorkspace<double> ws(3);
  EXPECT_EQ(ws.stage_state(Method::rk87), ws.k(13));
  EXPECT_EQ(ws.stage_state(Method::verner98), ws.k(16));
}

TEST(IntegratorMethods, InvalidMethodThrowsWithMessage) {
  TwoBody f;
  double x[6];
  kepler_state(0.1, 0.0, x);
  IntegratorOptions bad;
  bad.method = static_cast<Method>(7);
  IntegratorWorkspace<double> ws;
  try {
    sens::integrate_adaptive(f, 6, 6, 0.0, 1.0, x, bad, ws);
    FAIL() << "expected sens::Error";
  } catch (const sens::Error& e) {
    EXPECT_EQ(e.kind(), sens::ErrorKind::invalid_input);
    EXPECT_STREQ(e.what(), "method must be one of rk87, verner98, but the value 7 was given");
  }
}

}  // namespace
