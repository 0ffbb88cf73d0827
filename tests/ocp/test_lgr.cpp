// Flipped Legendre-Gauss-Radau nodes, weights and D~ (dual-number paper Eq. 12, 39-40): checked
// against closed forms and against exactness on polynomials, with expected values computed here
// independently of the code under test (Chebyshev polynomials by their own recurrences, monomial
// moments).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sens/error.hpp>
#include <sens/ocp/lgr.hpp>
#include <vector>

#include "sens_test/compare.hpp"

using sens::ocp::flipped_radau;

namespace {

using sens_test::nan_max;  // std::max(worst, NaN) would keep `worst`

// Chebyshev polynomials by their three-term recurrences in long double (accurate near x = +-1,
// unlike cos(k acos x)): T_{j+1} = 2x T_j - T_{j-1}, U_{j+1} = 2x U_j - U_{j-1}, T_k' = k U_{k-1}.
double cheb(int k, double xd) {
  const long double x = xd;
  long double t0 = 1, t1 = x;
  if (k == 0) return 1.0;
  for (int j = 1; j < k; ++j) {
    const long double t2 = 2 * x * t1 - t0;
    t0 = t1;
    t1 = t2;
  }
  return static_cast<double>(t1);
}
double cheb_d(int k, double xd) {
  if (k == 0) return 0.0;
  const long double x = xd;
  long double u0 = 1, u1 = 2 * x;  // U_0, U_1
  if (k == 1) return 1.0;
  for (int j = 1; j < k - 1; ++j) {
    const long double u2 = 2 * x * u1 - u0;
    u0 = u1;
    u1 = u2;
  }
  return static_cast<double>(k * u1);  // k U_{k-1}
}

}  // namespace

TEST(FlippedRadau, ClosedFormForThreePoints) {
  // The classical 3-point LGR rule (nodes -1, (1 -+ sqrt 6)/5; weights 2/9, (16 +- sqrt 6)/18),
  // mirrored.
  const auto s = flipped_radau(3);
  const double r6 = std::sqrt(6.0);
  ASSERT_EQ(s.tau.size(), 4u);
  EXPECT_EQ(s.tau[0], -1.0);
  EXPECT_NEAR(s.tau[1], (-1.0 - r6) / 5.0, 1e-15);
  EXPECT_NEAR(s.tau[2], (-1.0 + r6) / 5.0, 1e-15);
  EXPECT_EQ(s.tau[3], 1.0);
  EXPECT_NEAR(s.weights[0], (16.0 - r6) / 18.0, 1e-15);
  EXPECT_NEAR(s.weights[1], (16.0 + r6) / 18.0, 1e-15);
  EXPECT_NEAR(s.weights[2], 2.0 / 9.0, 1e-15);
}

TEST(FlippedRadau, TwoPointRule) {
  const auto s = flipped_radau(2);
  EXPECT_NEAR(s.tau[1], -1.0 / 3.0, 1e-16);
  EXPECT_NEAR(s.weights[0], 1.5, 1e-15);
  EXPECT_NEAR(s.weights[1], 0.5, 1e-15);
}

TEST(FlippedRadau, NodesAreOrderedAndEndIncluded) {
  for (int n : {1, 4, 17, 100, 301, 500}) {
    const auto s = flipped_radau(n);
    ASSERT_EQ(static_cast<int>(s.tau.size()), n + 1);
    EXPECT_EQ(s.tau.front(), -1.0);
    EXPECT_EQ(s.tau.back(), 1.0);
    for (int i = 1; i <= n; ++i) EXPECT_LT(s.tau[i - 1], s.tau[i]) << "n = " << n << ", i = " << i;
    EXPECT_GT(s.tau[1], -1.0);
  }
}

TEST(FlippedRadau, QuadratureExactToDegree2nMinus2) {
  for (int n : {2, 5, 20, 100, 300, 400}) {
    const auto s = flipped_radau(n);
    for (int k = 0; k <= 2 * n - 2; ++k) {
      double sum = 0.0;
      for (int i = 1; i <= n; ++i) sum += s.weights[i - 1] * std::pow(s.tau[i], k);
      const double exact = k % 2 ? 0.0 : 2.0 / (k + 1);
      ASSERT_NEAR(sum, exact, 4e-15 * std::sqrt(n)) << "n = " << n << ", degree " << k;
    }
  }
  // ... and not beyond: degree 2n - 1 is not integrated exactly (the rule is Radau, not Gauss).
  const auto s = flipped_radau(5);
  double sum = 0.0;
  for (int i = 1; i <= 5; ++i) sum += s.weights[i - 1] * std::pow(s.tau[i], 9);
  EXPECT_GT(std::fabs(sum - 0.0), 1e-3);
}

TEST(FlippedRadau, DifferentiationMatrixExactToDegreeN) {
  // Exact up to rounding: the error of row i is measured against the rounding scale of the
  // product, eps * sum_j |D~_ij| |p(tau_j)| (about eps n^2 at the ends of a 300-node matrix).
  const double eps = std::numeric_limits<double>::epsilon();
  for (int n : {3, 10, 50, 150, 300}) {
    const auto s = flipped_radau(n);
    double worst = 0.0;
    for (int k : {0, 1, 2, n / 2, n - 1, n}) {
      std::vector<double> v(n + 1);
      for (int j = 0; j <= n; ++j) v[j] = cheb(k, s.tau[j]);
      for (int i = 1; i <= n; ++i) {
        double d = 0.0, scale = 0.0;
        for (int j = 0; j <= n; ++j) {
          d += s.D(i, j) * v[j];
          scale += std::fabs(s.D(i, j) * v[j]);
        }
        worst = nan_max(worst, std::fabs(d - cheb_d(k, s.tau[i])) / (eps * std::max(scale, 1.0)));
      }
    }
    EXPECT_LT(worst, 64.0) << "n = " << n;
  }
}

TEST(FlippedRadau, RowsOfDSumToZero) {
  const auto s = flipped_radau(300);
  for (int i = 1; i <= 300; ++i) {
    double sum = 0.0, mag = 0.0;
    for (int j = 0; j <= 300; ++j) {
      sum += s.D(i, j);
      mag += std::fabs(s.D(i, j));
    }
    EXPECT_LE(std::fabs(sum), 1e-15 * mag);
  }
}

TEST(FlippedRadau, RejectsTooFewPoints) { EXPECT_THROW((void)flipped_radau(0), sens::Error); }

TEST(BarycentricInterpolant, ReproducesPolynomialsOfTheNodeDegree) {
  const int n = 60;
  const auto s = flipped_radau(n);
  sens::ocp::BarycentricInterpolant p(s.tau);
  std::vector<double> v(n + 1);
  for (int j = 0; j <= n; ++j) v[j] = cheb(n, s.tau[j]) + 0.5 * cheb(7, s.tau[j]);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int r = 0; r < 200; ++r) {
    const double x = u(rng);
    double out = 0.0;
    p.evaluate(x, v, 1, 1, &out);
    EXPECT_NEAR(out, cheb(n, x) + 0.5 * cheb(7, x), 1e-13);
  }
  double at_node = 0.0;
  p.evaluate(s.tau[10], v, 1, 1, &at_node);
  EXPECT_EQ(at_node, v[10]);
}
