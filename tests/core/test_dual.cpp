// Tests of what is particular to sens::Dual: construction and traits, the numbered pow edge cases,
// isfinite, a long chain (value bit for bit, derivatives against central differences), the Eigen
// glue. The rules it shares with HyperDual and HyperPair (every operation and elementary function
// against its analytic derivative and a central difference) are test_scalar_rules.cpp's.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <type_traits>

#include "scalar_test_support.hpp"
#include "sens/scalar/dual.hpp"
#include "sens/scalar/eigen_support.hpp"
#include "sens/scalar/scalar_traits.hpp"

namespace {

using namespace sens;
using namespace sens_test::scalar;
using D3 = Dual<3>;

// ---- construction -------------------------------------------------------------------------

TEST(Dual, Construction) {
  const D3 zero;
  EXPECT_EQ(zero.v, 0.0);
  const D3 c(2.5);
  EXPECT_EQ(c.v, 2.5);
  const D3 x = D3::variable(-1.5, 1);
  EXPECT_EQ(x.v, -1.5);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(zero.d[j], 0.0);
    EXPECT_EQ(c.d[j], 0.0);
    EXPECT_EQ(x.d[j], j == 1 ? 1.0 : 0.0);
  }
  EXPECT_EQ(value(x), -1.5);
  EXPECT_EQ(real_part(x), -1.5);
  static_assert(!std::is_convertible_v<double, D3>, "the scalar constructor must be explicit");
}

TEST(Dual, Constexpr) {
  constexpr D3 x = D3::variable(3.0, 0);
  constexpr D3 y = D3::variable(2.0, 1);
  constexpr D3 r = x * y / (x - 1.0);  // 6 / 2 = 3; d/dx = y/(x-1) - xy/(x-1)^2 = 1 - 1.5 = -0.5
  static_assert(r.v == 3.0 && r.d[0] == -0.5 && r.d[1] == 1.5 && r.d[2] == 0.0);
  EXPECT_EQ(r.v, 3.0);
}

TEST(Dual, Traits) {
  static_assert(ScalarTraits<D3>::width == 3 && ScalarTraits<D3>::is_dual && ScalarTraits<D3>::order == 1);
  static_assert(ScalarTraits<double>::width == 0 && !ScalarTraits<double>::is_dual);
  static_assert(ScalarTraits<std::complex<double>>::width == 0 && ScalarTraits<std::complex<double>>::is_complex);
  EXPECT_EQ(real_part(std::complex<double>(1.25, -3.0)), 1.25);
  EXPECT_EQ(real_part(0.5), 0.5);
  EXPECT_TRUE(isfinite(std::complex<double>(1.0, 2.0)));
  EXPECT_FALSE(isfinite(std::complex<double>(1.0, HUGE_VAL)));
}

// ---- elementary functions (the rules themselves: test_scalar_rules.cpp) ------------------

// The numbered cases of dual.hpp.
TEST(Dual, PowEdgeCases) {
  using D1 = Dual<1>;
  const D1 zero = D1::variable(0.0, 0);
  // 1. exponent 0: constant 1, also at base 0.
  D1 r = pow(zero, 0.0);
  EXPECT_EQ(r.v, 1.0);
  EXPECT_EQ(r.d[0], 0.0);
  r = pow(D1::variable(-2.0, 0), 0.0);
  EXPECT_EQ(r.v, 1.0);
  EXPECT_EQ(r.d[0], 0.0);
  // 2. base 0, integer exponent >= 1: exact.
  r = pow(zero, 1.0);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.d[0], 1.0);
  r = pow(zero, 2.0);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.d[0], 0.0);
  r = pow(zero, 3.0);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.d[0], 0.0);
  // ... and a negative base with an integer exponent.
  r = pow(D1::variable(-2.0, 0), 3.0);
  EXPECT_EQ(r.v, -8.0);
  EXPECT_EQ(r.d[0], 12.0);
  r = pow(D1::variable(-2.0, 0), -1.0);
  EXPECT_EQ(r.v, -0.5);
  EXPECT_EQ(r.d[0], -0.25);
  // 3. base 0 with 0 < p < 1: vertical tangent; negative base with non-integer p: NaN.
  r = pow(zero, 0.5);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.d[0], HUGE_VAL);
  r = pow(zero, 1.5);  // p > 1: derivative 0
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.d[0], 0.0);
  r = pow(D1::variable(-2.0, 0), 0.5);
  EXPECT_TRUE(std::isnan(r.v));
  EXPECT_TRUE(std::isnan(r.d[0]));
  // 4. constant base 0, exponent > 0: derivative 0; base > 0 regular; base < 0 no derivative.
  r = pow(0.0, D1::variable(2.0, 0));
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.d[0], 0.0);
  r = pow(2.0, D1::variable(3.0, 0));
  EXPECT_EQ(r.v, 8.0);
  EXPECT_REL(r.d[0], 8.0 * std::numbers::ln2, kExact);
  r = pow(-2.0, D1::variable(2.0, 0));
  EXPECT_EQ(r.v, 4.0);
  EXPECT_TRUE(std::isnan(r.d[0]));
  // 5. dual exponent without dual part: as pow(dual, double), no NaN for a negative base.
  r = pow(D1::variable(-2.0, 0), D1(3.0));
  EXPECT_EQ(r.v, -8.0);
  EXPECT_EQ(r.d[0], 12.0);
  r = pow(zero, D1(0.0));
  EXPECT_EQ(r.v, 1.0);
  EXPECT_EQ(r.d[0], 0.0);
  // 6. dual base without dual part: as pow(double, dual).
  r = pow(D1(0.0), D1::variable(2.0, 0));
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.d[0], 0.0);
  // 7. both varying: base 0 with exponent > 0 has no exponent partial; exponent 0 no base partial.
  using D2 = Dual<2>;
  D2 s = pow(D2::variable(0.0, 0), D2::variable(1.0, 1));
  EXPECT_EQ(s.v, 0.0);
  EXPECT_EQ(s.d[0], 1.0);
  EXPECT_EQ(s.d[1], 0.0);
  s = pow(D2::variable(0.0, 0), D2::variable(2.0, 1));
  EXPECT_EQ(s.v, 0.0);
  EXPECT_EQ(s.d[0], 0.0);
  EXPECT_EQ(s.d[1], 0.0);
  s = pow(D2::variable(3.0, 0), D2::variable(0.0, 1));
  EXPECT_EQ(s.v, 1.0);
  EXPECT_EQ(s.d[0], 0.0);
  EXPECT_REL(s.d[1], std::log(3.0), kExact);
}

TEST(Dual, IsFinite) {
  D3 x = D3::variable(1.0, 0);
  EXPECT_TRUE(isfinite(x));
  x.d[2] = HUGE_VAL;
  EXPECT_FALSE(isfinite(x));
  x.d[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(isfinite(x));
  x.d[2] = 0.0;
  x.v = -HUGE_VAL;
  EXPECT_FALSE(isfinite(x));
  EXPECT_FALSE(isfinite(sqrt(D3::variable(0.0, 1))));  // infinite derivative
  EXPECT_FALSE(isfinite(log(D3::variable(-1.0, 0))));
}

// The value part of a long chain is exactly the double computation (for all double, mixed and
// dual operations used).
TEST(Dual, ValueBitIdentical) {
  const auto chain = value_chain;
  for (const auto& p : {std::array<double, 3>{0.7, 1.9, 1.1}, std::array<double, 3>{1.3, -0.4, 2.2}}) {
    const double expected = chain(p[0], p[1], p[2]);
    const D3 r = chain(D3::variable(p[0], 0), D3::variable(p[1], 1), D3::variable(p[2], 2));
    EXPECT_EQ(r.v, expected);
    // The derivatives of the chain agree with central differences.
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(r.d[j], fd5(chain, p, j), 1e-7 * std::max(1.0, std::abs(r.d[j])));
    }
  }
}

// ---- Eigen --------------------------------------------------------------------------------

TEST(Dual, EigenMatrixTimesVector) {
  const double a[3][3] = {{1.0, 2.0, -1.0}, {0.5, -3.0, 2.0}, {4.0, 0.25, 1.5}};
  const double xs[3] = {0.3, -1.2, 2.0};
  // A(i, j) is a constant a_ij with a dual part (i + 1) along eps_j; x(j) is the variable number j.
  Eigen::Matrix<D3, 3, 3> A;
  Eigen::Matrix<D3, 3, 1> x;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      A(i, j) = D3(a[i][j]);
      A(i, j).d[j] = i + 1.0;
    }
    x(i) = D3::variable(xs[i], i);
  }
  const Eigen::Matrix<D3, 3, 1> y = A * x;
  for (int i = 0; i < 3; ++i) {
    double v = 0.0;
    for (int j = 0; j < 3; ++j) v += a[i][j] * xs[j];
    EXPECT_REL(y(i).v, v, kExact);
    // d y_i / d eps_k = sum_j (dA_ij/d eps_k) x_j + a_ik = (i + 1) x_k + a_ik.
    for (int k = 0; k < 3; ++k) EXPECT_REL(y(i).d[k], (i + 1.0) * xs[k] + a[i][k], kExact);
  }
}

TEST(Dual, EigenDoubleMatrixTimesDualScalar) {
  Eigen::Matrix3d M;
  M << 1.0, 2.0, 3.0, -4.0, 5.0, -6.0, 0.5, 0.25, -0.125;
  const D3 s = D3::variable(2.0, 1);
  const Eigen::Matrix<D3, 3, 3> P = M * s;
  const Eigen::Matrix<D3, 3, 3> Q = s * M;
  Eigen::Vector3d w(1.0, -2.0, 0.5);
  const Eigen::Matrix<D3, 3, 1> mixed = (M * w).cast<D3>() * s + w.cast<D3>();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(P(i, j).v, 2.0 * M(i, j));
      EXPECT_EQ(P(i, j).d[1], M(i, j));
      EXPECT_EQ(P(i, j).d[0], 0.0);
      EXPECT_EQ(Q(i, j).v, 2.0 * M(i, j));
      EXPECT_EQ(Q(i, j).d[1], M(i, j));
    }
    EXPECT_EQ(mixed(i).d[1], (M * w)(i));
  }
  // Reductions and norms use the scalar's own functions.
  Eigen::Matrix<D3, 3, 1> v;
  v << D3::variable(3.0, 0), D3::variable(4.0, 1), D3(0.0);
  const D3 n = v.norm();
  EXPECT_EQ(n.v, 5.0);
  EXPECT_REL(n.d[0], 0.6, kExact);
  EXPECT_REL(n.d[1], 0.8, kExact);
  EXPECT_EQ(v.sum().v, 7.0);
}

TEST(Dual, NumericLimits) {
  static_assert(std::numeric_limits<D3>::is_specialized);
  EXPECT_EQ(std::numeric_limits<D3>::max().v, std::numeric_limits<double>::max());
  EXPECT_EQ(std::numeric_limits<D3>::epsilon().v, std::numeric_limits<double>::epsilon());
  EXPECT_EQ(std::numeric_limits<D3>::lowest().v, -std::numeric_limits<double>::max());
  EXPECT_EQ(std::numeric_limits<D3>::digits10, std::numeric_limits<double>::digits10);
  EXPECT_EQ(std::numeric_limits<D3>::infinity().d[0], 0.0);
  EXPECT_EQ(Eigen::NumTraits<D3>::epsilon().v, std::numeric_limits<double>::epsilon());
  EXPECT_EQ(Eigen::NumTraits<D3>::highest().v, std::numeric_limits<double>::max());
  EXPECT_EQ(Eigen::NumTraits<D3>::digits10(), std::numeric_limits<double>::digits10);
  static_assert(Eigen::NumTraits<D3>::IsComplex == 0 && Eigen::NumTraits<D3>::RequireInitialization == 1);
}

}  // namespace
