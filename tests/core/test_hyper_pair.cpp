// Tests of what is particular to sens::HyperPair: its four parts (construction, the seed paper's
// Eq. 29), the numbered pow edge cases, isfinite, a long chain (every pair against HyperDual<3>),
// Rosenbrock, the Eigen glue. The rules it shares with Dual and HyperDual (every operation and
// elementary function, e1, e2 and e12 for every pair of variables against the analytic
// derivatives and central differences) are test_scalar_rules.cpp's.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>
#include <utility>

#include "scalar_test_support.hpp"
#include "sens/scalar/eigen_support.hpp"
#include "sens/scalar/hyper_pair.hpp"
#include "sens/scalar/scalar_traits.hpp"

namespace {

using namespace sens;
using namespace sens_test::scalar;
using HP = HyperPair;

// The hyper-pair variables of the point p for the pair (j, k): x_j along eps1, x_k along eps2.
std::array<HP, 3> seed(const Vec3& p, int j, int k) {
  std::array<HP, 3> x;
  for (int i = 0; i < 3; ++i) x[i] = HP::variable(p[i], i == j, i == k);
  return x;
}

// ---- construction -------------------------------------------------------------------------

TEST(HyperPair, Construction) {
  const HP zero;
  EXPECT_EQ(zero.v, 0.0);
  EXPECT_EQ(zero.e1, 0.0);
  EXPECT_EQ(zero.e2, 0.0);
  EXPECT_EQ(zero.e12, 0.0);
  const HP c(2.5);
  EXPECT_EQ(c.v, 2.5);
  EXPECT_EQ(c.e1 + c.e2 + c.e12, 0.0);
  const HP both = HP::variable(1.5, true, true);
  EXPECT_EQ(both.e1, 1.0);
  EXPECT_EQ(both.e2, 1.0);
  EXPECT_EQ(both.e12, 0.0);
  const HP first = HP::variable(1.5, true, false);
  EXPECT_EQ(first.e1, 1.0);
  EXPECT_EQ(first.e2, 0.0);
  const HP second = HP::variable(1.5, false, true);
  EXPECT_EQ(second.e1, 0.0);
  EXPECT_EQ(second.e2, 1.0);
  EXPECT_EQ(value(second), 1.5);
  EXPECT_EQ(real_part(second), 1.5);
  static_assert(!std::is_convertible_v<double, HP>, "the scalar constructor must be explicit");
  static_assert(ScalarTraits<HP>::width == 2 && ScalarTraits<HP>::is_hyper_pair && ScalarTraits<HP>::order == 2);
}

TEST(HyperPair, Constexpr) {
  constexpr HP x = HP::variable(3.0, true, true);
  constexpr HP r = x * x * x;  // x^3: 27, 27, 27, 6x = 18
  static_assert(r.v == 27.0 && r.e1 == 27.0 && r.e2 == 27.0 && r.e12 == 18.0);
  EXPECT_EQ(r.e12, 18.0);
}

// The seed paper's Eq. 29: f(x + h1 eps1 + h2 eps2) = f + h1 f' eps1 + h2 f' eps2 + h1 h2 f'' eps1 eps2.
TEST(HyperPair, SeedPaperEquation29) {
  const double x = 0.8, h1 = 0.5, h2 = -2.0;
  const HP r = exp(sin(HP(x, h1, h2, 0.0)));
  const double f = std::exp(std::sin(x));
  const double d1 = f * std::cos(x);
  const double d2 = f * (std::cos(x) * std::cos(x) - std::sin(x));
  EXPECT_EQ(r.v, f);
  EXPECT_REL(r.e1 / h1, d1, kExact);
  EXPECT_REL(r.e2 / h2, d1, kExact);
  EXPECT_REL(r.e12 / (h1 * h2), d2, kExact);
}

// ---- elementary functions (the rules themselves: test_scalar_rules.cpp) ------------------

// The numbered cases of hyper_dual.hpp, on a variable seeded along both eps1 and eps2 (so e12 is
// the second derivative).
TEST(HyperPair, PowEdgeCases) {
  const HP zero = HP::variable(0.0, true, true);
  auto expect = [](const HP& r, double v, double d1, double d2) {
    EXPECT_EQ(r.v, v);
    EXPECT_EQ(r.e1, d1);
    EXPECT_EQ(r.e2, d1);
    EXPECT_EQ(r.e12, d2);
  };
  expect(pow(zero, 0.0), 1.0, 0.0, 0.0);                                    // 1
  expect(pow(zero, 1.0), 0.0, 1.0, 0.0);                                    // 1b
  expect(pow(zero, 2.0), 0.0, 0.0, 2.0);                                    // 2
  expect(pow(zero, 3.0), 0.0, 0.0, 0.0);                                    // 2
  expect(pow(HP::variable(-2.0, true, true), 3.0), -8.0, 12.0, -12.0);      // 2, negative base
  EXPECT_EQ(pow(zero, 0.5).e1, HUGE_VAL);                                   // 3
  EXPECT_EQ(pow(zero, 1.5).e12, HUGE_VAL);                                  // 3
  expect(pow(0.0, HP::variable(2.0, true, true)), 0.0, 0.0, 0.0);           // 4
  expect(pow(HP::variable(-2.0, true, true), HP(3.0)), -8.0, 12.0, -12.0);  // 5
  expect(pow(HP(0.0), HP::variable(2.0, true, true)), 0.0, 0.0, 0.0);       // 6
  // 7: base along eps1, exponent along eps2, base 0 and exponent 2: d/da = 0, d/db = 0, d2/da db = 0.
  const HP s = pow(HP::variable(0.0, true, false), HP::variable(2.0, false, true));
  EXPECT_EQ(s.v, 0.0);
  EXPECT_EQ(s.e1, 0.0);
  EXPECT_EQ(s.e2, 0.0);
  EXPECT_EQ(s.e12, 0.0);
  const HP t = pow(HP::variable(3.0, true, false), HP::variable(0.0, false, true));
  EXPECT_EQ(t.v, 1.0);
  EXPECT_EQ(t.e1, 0.0);
  EXPECT_REL(t.e2, std::log(3.0), kExact);
  EXPECT_REL(t.e12, 1.0 / 3.0, kExact);
}

TEST(HyperPair, IsFinite) {
  EXPECT_TRUE(isfinite(HP(1.0, 2.0, 3.0, 4.0)));
  EXPECT_FALSE(isfinite(HP(HUGE_VAL, 0.0, 0.0, 0.0)));
  EXPECT_FALSE(isfinite(HP(1.0, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0)));
  EXPECT_FALSE(isfinite(HP(1.0, 0.0, -HUGE_VAL, 0.0)));
  EXPECT_FALSE(isfinite(HP(1.0, 0.0, 0.0, HUGE_VAL)));
  EXPECT_FALSE(isfinite(sqrt(HP::variable(0.0, true, false))));
}

TEST(HyperPair, ValueBitIdentical) {
  const auto chain = value_chain;
  for (const Vec3& p : {Vec3{0.7, 1.9, 1.1}, Vec3{1.3, -0.4, 2.2}}) {
    const double expected = chain(p[0], p[1], p[2]);
    // Every pair agrees with HyperDual<3> (the same coefficients, another storage).
    const HyperDual<3> h =
        chain(HyperDual<3>::variable(p[0], 0), HyperDual<3>::variable(p[1], 1), HyperDual<3>::variable(p[2], 2));
    for (int j = 0; j < 3; ++j) {
      for (int k = j; k < 3; ++k) {
        const auto x = seed(p, j, k);
        const HP r = chain(x[0], x[1], x[2]);
        EXPECT_EQ(r.v, expected);
        EXPECT_REL(r.e1, h.g[j], 1e-13);
        EXPECT_REL(r.e2, h.g[k], 1e-13);
        EXPECT_REL(r.e12, h.hess(j, k), 1e-12);
      }
    }
  }
}

TEST(HyperPair, RosenbrockHessian) {
  auto rosenbrock = [](auto x, auto y) {
    auto a = 1.0 - x;
    auto b = y - x * x;
    return a * a + 100.0 * b * b;
  };
  for (auto [x, y] : {std::pair{-1.2, 1.0}, std::pair{1.0, 1.0}, std::pair{0.3, -0.7}, std::pair{2.0, 3.5}}) {
    SCOPED_TRACE(::testing::Message() << "x = " << x << ", y = " << y);
    const double b = y - x * x;
    const HP xx = rosenbrock(HP::variable(x, true, true), HP(y));
    const HP xy = rosenbrock(HP::variable(x, true, false), HP::variable(y, false, true));
    const HP yy = rosenbrock(HP(x), HP::variable(y, true, true));
    EXPECT_EQ(xx.v, rosenbrock(x, y));
    EXPECT_REL(xx.e1, -2.0 * (1.0 - x) - 400.0 * x * b, 1e-14);
    EXPECT_REL(xy.e2, 200.0 * b, 1e-14);
    EXPECT_REL(xx.e12, 2.0 - 400.0 * b + 800.0 * x * x, 1e-14);
    EXPECT_EQ(xy.e12, -400.0 * x);
    EXPECT_EQ(yy.e12, 200.0);
  }
}

// ---- Eigen --------------------------------------------------------------------------------

TEST(HyperPair, EigenMatrixTimesVector) {
  // y = A x with x_0 along eps1, x_1 along eps2: y_i.e1 = A_i0, y_i.e2 = A_i1, e12 = 0; and
  // f = x^T A x has e12 = A_01 + A_10.
  Eigen::Matrix2d A;
  A << 2.0, -1.0, 0.5, 3.0;
  Eigen::Matrix<HP, 2, 1> x;
  x << HP::variable(0.4, true, false), HP::variable(-1.1, false, true);
  const Eigen::Matrix<HP, 2, 1> y = A.cast<HP>() * x;
  const HP f = x.dot(y);
  const Eigen::Matrix<HP, 2, 2> scaled = A * HP(2.0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(y(i).e1, A(i, 0));
    EXPECT_EQ(y(i).e2, A(i, 1));
    EXPECT_EQ(y(i).e12, 0.0);
    EXPECT_EQ(scaled(i, 1).v, 2.0 * A(i, 1));
  }
  EXPECT_EQ(f.e12, A(0, 1) + A(1, 0));
}

TEST(HyperPair, NumericLimits) {
  static_assert(std::numeric_limits<HP>::is_specialized);
  EXPECT_EQ(std::numeric_limits<HP>::max().v, std::numeric_limits<double>::max());
  EXPECT_EQ(std::numeric_limits<HP>::epsilon().e12, 0.0);
  EXPECT_EQ(Eigen::NumTraits<HP>::epsilon().v, std::numeric_limits<double>::epsilon());
  EXPECT_EQ(Eigen::NumTraits<HP>::dummy_precision().v, 1e-12);
  static_assert(Eigen::NumTraits<HP>::IsComplex == 0 && Eigen::NumTraits<HP>::RequireInitialization == 1);
}

}  // namespace
