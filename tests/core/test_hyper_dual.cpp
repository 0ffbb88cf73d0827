// Tests of what is particular to sens::HyperDual: the packed Hessian storage, construction, the
// numbered pow edge cases (first and second derivative), isfinite, a long chain (gradient against
// Dual, Hessian against central differences of it), Rosenbrock and a width-6 Hessian, the Eigen
// glue. The rules it shares with Dual and HyperPair (every operation and elementary function,
// gradient and full Hessian against the analytic ones and central differences) are
// test_scalar_rules.cpp's.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>
#include <utility>

#include "scalar_test_support.hpp"
#include "sens/scalar/eigen_support.hpp"
#include "sens/scalar/hyper_dual.hpp"
#include "sens/scalar/scalar_traits.hpp"

namespace {

using namespace sens;
using namespace sens_test::scalar;
using H3 = HyperDual<3>;

// ---- construction and storage -------------------------------------------------------------

TEST(HyperDual, SymIndex) {
  // Row-wise packing of the upper triangle: (0,0) (0,1) (0,2) (0,3) (1,1) (1,2) (1,3) (2,2) ...
  int expected = 0;
  for (int j = 0; j < 4; ++j) {
    for (int k = j; k < 4; ++k) {
      EXPECT_EQ(sym_index(j, k, 4), expected);
      EXPECT_EQ(sym_index(k, j, 4), expected);
      ++expected;
    }
  }
  EXPECT_EQ(expected, 10);
  static_assert(sym_index(0, 0, 3) == 0 && sym_index(0, 2, 3) == 2 && sym_index(1, 1, 3) == 3 &&
                sym_index(1, 2, 3) == 4 && sym_index(2, 2, 3) == 5 && sym_index(2, 1, 3) == 4);
  static_assert(H3::hess_size == 6 && HyperDual<8>::hess_size == 36);
  static_assert(sizeof(HyperDual<8>) == (1 + 8 + 36) * sizeof(double));
}

TEST(HyperDual, Construction) {
  const H3 zero;
  const H3 c(2.5);
  const H3 x = H3::variable(-1.5, 2);
  EXPECT_EQ(zero.v, 0.0);
  EXPECT_EQ(c.v, 2.5);
  EXPECT_EQ(x.v, -1.5);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(zero.g[j], 0.0);
    EXPECT_EQ(c.g[j], 0.0);
    EXPECT_EQ(x.g[j], j == 2 ? 1.0 : 0.0);
  }
  for (int i = 0; i < H3::hess_size; ++i) {
    EXPECT_EQ(zero.h[i], 0.0);
    EXPECT_EQ(c.h[i], 0.0);
    EXPECT_EQ(x.h[i], 0.0);
  }
  EXPECT_EQ(value(x), -1.5);
  EXPECT_EQ(real_part(x), -1.5);
  static_assert(!std::is_convertible_v<double, H3>, "the scalar constructor must be explicit");
  static_assert(ScalarTraits<H3>::width == 3 && ScalarTraits<H3>::is_hyper_dual && ScalarTraits<H3>::order == 2);
  static_assert(!ScalarTraits<H3>::is_dual && !ScalarTraits<H3>::is_hyper_pair);
}

TEST(HyperDual, HessAccessorIsSymmetric) {
  H3 a;
  for (int i = 0; i < H3::hess_size; ++i) a.h[i] = 10.0 + i;
  EXPECT_EQ(a.hess(0, 1), 11.0);
  EXPECT_EQ(a.hess(1, 0), 11.0);
  EXPECT_EQ(a.hess(2, 1), 14.0);
  EXPECT_EQ(a.hess(2, 2), 15.0);
}

TEST(HyperDual, Constexpr) {
  constexpr H3 x = H3::variable(3.0, 0);
  constexpr H3 y = H3::variable(2.0, 1);
  constexpr H3 r = x * x * y;  // x^2 y: g = (2xy, x^2, 0), H_xx = 2y, H_xy = 2x
  static_assert(r.v == 18.0 && r.g[0] == 12.0 && r.g[1] == 9.0 && r.hess(0, 0) == 4.0 && r.hess(0, 1) == 6.0 &&
                r.hess(1, 1) == 0.0);
  EXPECT_EQ(r.v, 18.0);
}

// ---- elementary functions (the rules themselves: test_scalar_rules.cpp) ------------------

// The numbered cases of hyper_dual.hpp, first and second derivative.
TEST(HyperDual, PowEdgeCases) {
  using H1 = HyperDual<1>;
  const H1 zero = H1::variable(0.0, 0);
  auto expect = [](const H1& r, double v, double g, double h) {
    EXPECT_EQ(r.v, v);
    EXPECT_EQ(r.g[0], g);
    EXPECT_EQ(r.h[0], h);
  };
  expect(pow(zero, 0.0), 1.0, 0.0, 0.0);                       // 1
  expect(pow(H1::variable(-2.0, 0), 0.0), 1.0, 0.0, 0.0);      // 1
  expect(pow(zero, 1.0), 0.0, 1.0, 0.0);                       // 1b
  expect(pow(zero, 2.0), 0.0, 0.0, 2.0);                       // 2
  expect(pow(zero, 3.0), 0.0, 0.0, 0.0);                       // 2
  expect(pow(H1::variable(-2.0, 0), 3.0), -8.0, 12.0, -12.0);  // 2, negative base
  const H1 half = pow(zero, 0.5);                              // 3
  EXPECT_EQ(half.g[0], HUGE_VAL);
  EXPECT_EQ(pow(zero, 1.5).g[0], 0.0);
  EXPECT_EQ(pow(zero, 1.5).h[0], HUGE_VAL);
  EXPECT_TRUE(std::isnan(pow(H1::variable(-2.0, 0), 0.5).g[0]));
  expect(pow(0.0, H1::variable(2.0, 0)), 0.0, 0.0, 0.0);  // 4
  const H1 two = pow(2.0, H1::variable(3.0, 0));
  EXPECT_EQ(two.v, 8.0);
  EXPECT_REL(two.g[0], 8.0 * std::numbers::ln2, kExact);
  EXPECT_REL(two.h[0], 8.0 * std::numbers::ln2 * std::numbers::ln2, kExact);
  expect(pow(H1::variable(-2.0, 0), H1(3.0)), -8.0, 12.0, -12.0);  // 5
  expect(pow(H1(0.0), H1::variable(2.0, 0)), 0.0, 0.0, 0.0);       // 6
  // 7: both varying at base 0.
  using H2 = HyperDual<2>;
  H2 s = pow(H2::variable(0.0, 0), H2::variable(2.0, 1));
  EXPECT_EQ(s.v, 0.0);
  EXPECT_EQ(s.g[0], 0.0);
  EXPECT_EQ(s.g[1], 0.0);
  EXPECT_EQ(s.hess(0, 0), 2.0);
  EXPECT_EQ(s.hess(0, 1), 0.0);
  EXPECT_EQ(s.hess(1, 1), 0.0);
  s = pow(H2::variable(0.0, 0), H2::variable(3.0, 1));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s.h[i], 0.0);
  // exponent 0 with both varying: d/da = d2/da2 = 0, d/db = log(a), d2/da db = 1/a.
  s = pow(H2::variable(3.0, 0), H2::variable(0.0, 1));
  EXPECT_EQ(s.v, 1.0);
  EXPECT_EQ(s.g[0], 0.0);
  EXPECT_REL(s.g[1], std::log(3.0), kExact);
  EXPECT_EQ(s.hess(0, 0), 0.0);
  EXPECT_REL(s.hess(0, 1), 1.0 / 3.0, kExact);
  EXPECT_REL(s.hess(1, 1), std::log(3.0) * std::log(3.0), kExact);
}

TEST(HyperDual, IsFinite) {
  H3 x = H3::variable(1.0, 0);
  EXPECT_TRUE(isfinite(x));
  x.h[4] = HUGE_VAL;
  EXPECT_FALSE(isfinite(x));
  x.h[4] = 0.0;
  x.g[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(isfinite(x));
  x.g[1] = 0.0;
  x.v = HUGE_VAL;
  EXPECT_FALSE(isfinite(x));
  EXPECT_FALSE(isfinite(pow(HyperDual<1>::variable(0.0, 0), 1.5)));  // infinite curvature
}

TEST(HyperDual, ValueBitIdentical) {
  const auto chain = value_chain;
  for (const Vec3& p : {Vec3{0.7, 1.9, 1.1}, Vec3{1.3, -0.4, 2.2}}) {
    const H3 r = chain(H3::variable(p[0], 0), H3::variable(p[1], 1), H3::variable(p[2], 2));
    EXPECT_EQ(r.v, chain(p[0], p[1], p[2]));
    // Gradient against the Dual gradient, Hessian against differences of it.
    const Dual<3> d = chain(Dual<3>::variable(p[0], 0), Dual<3>::variable(p[1], 1), Dual<3>::variable(p[2], 2));
    for (int j = 0; j < 3; ++j) {
      EXPECT_REL(r.g[j], d.d[j], 1e-13);
      auto grad_j = [&](double x, double y, double z) {
        return chain(Dual<3>::variable(x, 0), Dual<3>::variable(y, 1), Dual<3>::variable(z, 2)).d[j];
      };
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(r.hess(j, k), fd5(grad_j, p, k), 1e-7 * std::max(1.0, std::abs(r.hess(j, k))));
      }
    }
  }
}

// Rosenbrock f = (1 - x)^2 + 100 (y - x^2)^2:
//   grad = (-2 (1 - x) - 400 x (y - x^2), 200 (y - x^2)),
//   H = [[2 - 400 (y - x^2) + 800 x^2, -400 x], [-400 x, 200]].
TEST(HyperDual, RosenbrockHessian) {
  auto rosenbrock = [](auto x, auto y) {
    auto a = 1.0 - x;
    auto b = y - x * x;
    return a * a + 100.0 * b * b;
  };
  using H2 = HyperDual<2>;
  for (auto [x, y] : {std::pair{-1.2, 1.0}, std::pair{1.0, 1.0}, std::pair{0.3, -0.7}, std::pair{2.0, 3.5}}) {
    SCOPED_TRACE(::testing::Message() << "x = " << x << ", y = " << y);
    const H2 f = rosenbrock(H2::variable(x, 0), H2::variable(y, 1));
    EXPECT_EQ(f.v, rosenbrock(x, y));
    const double b = y - x * x;
    EXPECT_REL(f.g[0], -2.0 * (1.0 - x) - 400.0 * x * b, 1e-14);
    EXPECT_REL(f.g[1], 200.0 * b, 1e-14);
    EXPECT_REL(f.hess(0, 0), 2.0 - 400.0 * b + 800.0 * x * x, 1e-14);
    EXPECT_EQ(f.hess(0, 1), -400.0 * x);
    EXPECT_EQ(f.hess(1, 1), 200.0);
  }
}

// A width-6 Hessian against finite differences of the Dual<6> gradient.
TEST(HyperDual, WideHessian) {
  auto f = [](const auto& p) {
    return exp(p[0] * p[1]) * sin(p[2] + p[3] * p[4]) / (1.0 + p[5] * p[5]) + sqrt(p[0] * p[0] + p[4]) * p[5];
  };
  const double p0[6] = {0.3, -0.7, 1.1, 0.4, 0.9, -1.3};
  std::array<HyperDual<6>, 6> ph;
  for (int j = 0; j < 6; ++j) ph[j] = HyperDual<6>::variable(p0[j], j);
  const HyperDual<6> r = f(ph);
  for (int j = 0; j < 6; ++j) {
    for (int k = 0; k < 6; ++k) {
      auto grad_j_at = [&](double s) {
        std::array<Dual<6>, 6> pd;
        for (int i = 0; i < 6; ++i) pd[i] = Dual<6>::variable(p0[i] + (i == k ? s : 0.0), i);
        return f(pd).d[j];
      };
      const double h = 1e-3;
      const double fd = (-grad_j_at(2 * h) + 8 * grad_j_at(h) - 8 * grad_j_at(-h) + grad_j_at(-2 * h)) / (12 * h);
      EXPECT_NEAR(r.hess(j, k), fd, 1e-8 * std::max(1.0, std::abs(fd))) << "H(" << j << ", " << k << ")";
    }
  }
}

// ---- Eigen --------------------------------------------------------------------------------

TEST(HyperDual, EigenQuadraticForm) {
  // f(p) = p^T A p with a constant symmetric A: grad = 2 A p, H = 2 A.
  Eigen::Matrix3d A;
  A << 2.0, -1.0, 0.5, -1.0, 3.0, 0.25, 0.5, 0.25, 1.5;
  const double p[3] = {0.4, -1.1, 2.0};
  Eigen::Matrix<H3, 3, 1> x;
  for (int j = 0; j < 3; ++j) x(j) = H3::variable(p[j], j);
  const Eigen::Matrix<H3, 3, 1> Ax = A.cast<H3>() * x;
  const H3 f = x.dot(Ax);
  const Eigen::Matrix<H3, 3, 3> scaled = A * H3(2.0);  // double matrix times a hyper-dual scalar
  for (int j = 0; j < 3; ++j) {
    double g = 0.0;
    for (int k = 0; k < 3; ++k) g += 2.0 * A(j, k) * p[k];
    EXPECT_REL(f.g[j], g, kExact);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(f.hess(j, k), 2.0 * A(j, k));
      EXPECT_EQ(scaled(j, k).v, 2.0 * A(j, k));
    }
  }
}

TEST(HyperDual, NumericLimits) {
  static_assert(std::numeric_limits<H3>::is_specialized);
  EXPECT_EQ(std::numeric_limits<H3>::max().v, std::numeric_limits<double>::max());
  EXPECT_EQ(std::numeric_limits<H3>::epsilon().v, std::numeric_limits<double>::epsilon());
  EXPECT_EQ(std::numeric_limits<H3>::lowest().h[5], 0.0);
  EXPECT_EQ(Eigen::NumTraits<H3>::epsilon().v, std::numeric_limits<double>::epsilon());
  EXPECT_EQ(Eigen::NumTraits<H3>::lowest().v, std::numeric_limits<double>::lowest());
  static_assert(Eigen::NumTraits<H3>::IsComplex == 0 && Eigen::NumTraits<H3>::RequireInitialization == 1);
}

}  // namespace
