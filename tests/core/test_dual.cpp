// Tests of sens::Dual: every rule against its analytic derivative (to 1e-14, relative) and
// against a 5-point central difference of the plain-double function (to 1e-8); the value part is
// checked bit for bit against the double computation.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <type_traits>
#include <utility>

#include "sens/scalar/dual.hpp"
#include "sens/scalar/eigen_support.hpp"
#include "sens/scalar/scalar_traits.hpp"

namespace {

using namespace sens;
using D3 = Dual<3>;

constexpr double kExact = 1e-14;  // analytic rule, relative
constexpr double kFd = 1e-8;      // 5-point central difference, relative to max(1, |expected|)

// |actual - expected| <= tol, with the operands printed on failure.
::testing::AssertionResult Close(const char* a_expr, const char* e_expr, const char*, double a, double e, double tol) {
  if (std::abs(a - e) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a_expr << " = " << a << " differs from " << e_expr << " = " << e << " by "
                                       << std::abs(a - e) << " > " << tol;
}
#define EXPECT_REL(a, e, rel) EXPECT_PRED_FORMAT3(Close, a, e, (rel)*std::abs(e) + ((e) == 0.0 ? (rel) : 0.0))
#define EXPECT_FD(a, e) EXPECT_PRED_FORMAT3(Close, a, e, kFd* std::max(1.0, std::abs(e)))

// 5-point central difference of f(p) in coordinate j: (-f(+2h) + 8 f(+h) - 8 f(-h) + f(-2h)) / 12h.
template <class F>
double fd5(F f, const double (&p)[3], int j) {
  const double h = 1e-3 * std::max(1.0, std::abs(p[j]));
  auto at = [&](double s) {
    double q[3] = {p[0], p[1], p[2]};
    q[j] += s;
    return f(q[0], q[1], q[2]);
  };
  return (-at(2 * h) + 8 * at(h) - 8 * at(-h) + at(-2 * h)) / (12 * h);
}

// A unary rule f with analytic derivative df, exercised through F(x, y, z) = f(x y + z) on
// Dual<3> at points chosen so that u = x y + z takes each value in us.
//   dF/dx = f'(u) y,  dF/dy = f'(u) x,  dF/dz = f'(u).
template <class F, class DF>
void check_unary(F f, DF df, std::initializer_list<double> us) {
  for (double u0 : us) {
    SCOPED_TRACE(::testing::Message() << "u = " << u0);
    const double y = 0.75, z = 0.125, x = (u0 - z) / y;
    auto comp = [&](auto X, auto Y, auto Z) { return f(X * Y + Z); };
    const D3 r = comp(D3::variable(x, 0), D3::variable(y, 1), D3::variable(z, 2));
    const double u = x * y + z;
    EXPECT_EQ(r.v, f(u));
    const double expected[3] = {df(u) * y, df(u) * x, df(u)};
    const double p[3] = {x, y, z};
    for (int j = 0; j < 3; ++j) {
      EXPECT_REL(r.d[j], expected[j], kExact);
      EXPECT_FD(r.d[j], fd5(comp, p, j));
    }
  }
}

// A binary rule f(a, b) with analytic partials fa, fb, exercised through
// F(x, y, z) = f(x + z, y z) on Dual<3>, at points chosen so that (a, b) takes each value in ab.
//   dF/dx = fa,  dF/dy = fb z,  dF/dz = fa + fb y.
template <class F, class FA, class FB>
void check_binary(F f, FA fa, FB fb, std::initializer_list<std::pair<double, double>> ab) {
  for (auto [a0, b0] : ab) {
    SCOPED_TRACE(::testing::Message() << "a = " << a0 << ", b = " << b0);
    const double z = 0.625, x = a0 - z, y = b0 / z;
    auto comp = [&](auto X, auto Y, auto Z) { return f(X + Z, Y * Z); };
    const D3 r = comp(D3::variable(x, 0), D3::variable(y, 1), D3::variable(z, 2));
    const double a = x + z, b = y * z;
    EXPECT_EQ(r.v, f(a, b));
    const double pa = fa(a, b), pb = fb(a, b);
    const double expected[3] = {pa, pb * z, pa + pb * y};
    const double mag[3] = {std::abs(pa), std::abs(pb * z), std::abs(pa) + std::abs(pb * y)};
    const double p[3] = {x, y, z};
    for (int j = 0; j < 3; ++j) {
      EXPECT_PRED_FORMAT3(Close, r.d[j], expected[j], kExact * mag[j]);
      EXPECT_FD(r.d[j], fd5(comp, p, j));
    }
  }
}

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

// ---- arithmetic ---------------------------------------------------------------------------

TEST(Dual, UnaryPlusMinus) {
  check_unary([](auto u) { return +u; }, [](double) { return 1.0; }, {-1.5, 0.5});
  check_unary([](auto u) { return -u; }, [](double) { return -1.0; }, {-1.5, 0.5});
}

TEST(Dual, Add) {
  check_binary([](auto a, auto b) { return a + b; }, [](double, double) { return 1.0; },
               [](double, double) { return 1.0; }, {{0.5, 1.5}, {-2.0, 3.0}});
}

TEST(Dual, Subtract) {
  check_binary([](auto a, auto b) { return a - b; }, [](double, double) { return 1.0; },
               [](double, double) { return -1.0; }, {{0.5, 1.5}, {-2.0, 3.0}});
}

TEST(Dual, Multiply) {
  check_binary([](auto a, auto b) { return a * b; }, [](double, double b) { return b; },
               [](double a, double) { return a; }, {{0.5, 1.5}, {-2.0, 3.0}});
}

TEST(Dual, Divide) {
  check_binary([](auto a, auto b) { return a / b; }, [](double, double b) { return 1.0 / b; },
               [](double a, double b) { return -a / (b * b); }, {{0.5, 1.5}, {-2.0, 3.0}, {1.0, -0.7}});
}

TEST(Dual, MixedWithDouble) {
  check_unary([](auto u) { return u + 2.5; }, [](double) { return 1.0; }, {-1.5, 0.5});
  check_unary([](auto u) { return 2.5 + u; }, [](double) { return 1.0; }, {-1.5, 0.5});
  check_unary([](auto u) { return u - 2.5; }, [](double) { return 1.0; }, {-1.5, 0.5});
  check_unary([](auto u) { return 2.5 - u; }, [](double) { return -1.0; }, {-1.5, 0.5});
  check_unary([](auto u) { return u * 2.5; }, [](double) { return 2.5; }, {-1.5, 0.5});
  check_unary([](auto u) { return 2.5 * u; }, [](double) { return 2.5; }, {-1.5, 0.5});
  check_unary([](auto u) { return u / 2.5; }, [](double) { return 0.4; }, {-1.5, 0.5});
  check_unary([](auto u) { return 2.5 / u; }, [](double u) { return -2.5 / (u * u); }, {-1.5, 0.5});
  // Integer literals convert to double.
  const D3 x = D3::variable(3.0, 0);
  const D3 r = 2 * x + 1 - x / 2;
  EXPECT_EQ(r.v, 5.5);
  EXPECT_EQ(r.d[0], 1.5);
}

TEST(Dual, CompoundAssignment) {
  const D3 a = D3::variable(1.5, 0) * D3::variable(-0.5, 1);
  const D3 b = D3::variable(2.0, 2) + D3::variable(0.25, 0);
  auto same = [](const D3& p, const D3& q) {
    EXPECT_EQ(p.v, q.v);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(p.d[j], q.d[j]);
  };
  D3 r = a;
  r += b;
  same(r, a + b);
  r = a;
  r -= b;
  same(r, a - b);
  r = a;
  r *= b;
  same(r, a * b);
  r = a;
  r /= b;
  same(r, a / b);
  r = a;
  r += 3.0;
  same(r, a + 3.0);
  r = a;
  r -= 3.0;
  same(r, a - 3.0);
  r = a;
  r *= 3.0;
  same(r, a * 3.0);
  r = a;
  r /= 3.0;
  same(r, a / 3.0);
}

TEST(Dual, Comparisons) {
  D3 a = D3::variable(1.0, 0);
  D3 b(2.0);
  b.d[1] = -7.0;  // the dual parts play no role
  EXPECT_TRUE(a < b);
  EXPECT_TRUE(b > a);
  EXPECT_TRUE(a <= b);
  EXPECT_TRUE(a <= D3(1.0));
  EXPECT_TRUE(b >= a);
  EXPECT_TRUE(a == D3(1.0));
  EXPECT_TRUE(a != b);
  EXPECT_FALSE(a == b);
  EXPECT_TRUE(a < 1.5);
  EXPECT_TRUE(a > 0.5);
  EXPECT_TRUE(a <= 1.0);
  EXPECT_TRUE(a >= 1.0);
  EXPECT_TRUE(a == 1.0);
  EXPECT_TRUE(a != 2.0);
  EXPECT_TRUE(0.5 < a);
  EXPECT_TRUE(1.5 > a);
  EXPECT_TRUE(1.0 <= a);
  EXPECT_TRUE(1.0 >= a);
  EXPECT_TRUE(1.0 == a);
  EXPECT_TRUE(2.0 != a);
  EXPECT_FALSE(a < 1.0);
  EXPECT_FALSE(2.0 < a);
}

// ---- elementary functions -----------------------------------------------------------------

TEST(Dual, Sqrt) {
  check_unary([](auto u) { return sqrt(u); }, [](double u) { return 0.5 / std::sqrt(u); }, {0.3, 1.0, 2.5, 40.0});
}

TEST(Dual, Cbrt) {
  check_unary([](auto u) { return cbrt(u); }, [](double u) { return std::pow(std::cbrt(u), -2.0) / 3.0; },
              {-2.0, 0.3, 1.0, 8.5});
}

TEST(Dual, Exp) {
  check_unary([](auto u) { return exp(u); }, [](double u) { return std::exp(u); }, {-1.5, 0.0, 0.7, 2.0});
}

TEST(Dual, Log) {
  check_unary([](auto u) { return log(u); }, [](double u) { return 1.0 / u; }, {0.3, 1.0, 2.5, 10.0});
}

TEST(Dual, Sin) {
  check_unary([](auto u) { return sin(u); }, [](double u) { return std::cos(u); }, {-2.0, 0.0, 0.7, 3.0});
}

TEST(Dual, Cos) {
  check_unary([](auto u) { return cos(u); }, [](double u) { return -std::sin(u); }, {-2.0, 0.4, 0.7, 3.0});
}

TEST(Dual, Tan) {
  check_unary([](auto u) { return tan(u); }, [](double u) { return 1.0 / (std::cos(u) * std::cos(u)); },
              {-1.0, 0.0, 0.7, 1.2});
}

TEST(Dual, Asin) {
  check_unary([](auto u) { return asin(u); }, [](double u) { return 1.0 / std::sqrt((1.0 - u) * (1.0 + u)); },
              {-0.8, 0.0, 0.3, 0.7});
}

TEST(Dual, Acos) {
  check_unary([](auto u) { return acos(u); }, [](double u) { return -1.0 / std::sqrt((1.0 - u) * (1.0 + u)); },
              {-0.8, 0.0, 0.3, 0.7});
}

TEST(Dual, Atan) {
  check_unary([](auto u) { return atan(u); }, [](double u) { return 1.0 / (1.0 + u * u); }, {-3.0, 0.0, 0.3, 1.7});
}

TEST(Dual, Atan2) {
  // All four quadrants (a is the y argument, b the x argument).
  check_binary([](auto a, auto b) { return atan2(a, b); }, [](double a, double b) { return b / (a * a + b * b); },
               [](double a, double b) { return -a / (a * a + b * b); },
               {{1.0, 2.0}, {1.0, -2.0}, {-1.0, -2.0}, {-1.0, 2.0}, {0.3, 0.0001}});
  const double q[4][2] = {{1.0, 2.0}, {1.0, -2.0}, {-1.0, -2.0}, {-1.0, 2.0}};
  const double t = std::atan(0.5), pi = std::numbers::pi;
  const double angle[4] = {t, pi - t, -pi + t, -t};
  for (int i = 0; i < 4; ++i) {
    const Dual<2> r = atan2(Dual<2>::variable(q[i][0], 0), Dual<2>::variable(q[i][1], 1));
    EXPECT_NEAR(r.v, angle[i], 4e-16 * std::numbers::pi);
    EXPECT_REL(r.d[0], q[i][1] / 5.0, kExact);
    EXPECT_REL(r.d[1], -q[i][0] / 5.0, kExact);
  }
}

TEST(Dual, Atan2MixedWithDouble) {
  for (double x : {2.0, -2.0}) {
    check_unary([x](auto u) { return atan2(u, x); }, [x](double u) { return x / (x * x + u * u); }, {-1.0, 1.0});
  }
  for (double y : {1.0, -1.0}) {
    check_unary([y](auto u) { return atan2(y, u); }, [y](double u) { return -y / (u * u + y * y); }, {-2.0, 2.0});
  }
}

TEST(Dual, Sinh) {
  check_unary([](auto u) { return sinh(u); }, [](double u) { return std::cosh(u); }, {-1.5, 0.0, 0.7, 2.0});
}

TEST(Dual, Cosh) {
  check_unary([](auto u) { return cosh(u); }, [](double u) { return std::sinh(u); }, {-1.5, 0.3, 0.7, 2.0});
}

TEST(Dual, Tanh) {
  check_unary([](auto u) { return tanh(u); }, [](double u) { return 1.0 / (std::cosh(u) * std::cosh(u)); },
              {-1.2, 0.0, 0.3, 0.9});
}

TEST(Dual, Abs) {
  check_unary([](auto u) { return abs(u); }, [](double u) { return u < 0 ? -1.0 : 1.0; }, {-1.5, -0.2, 0.7});
  check_unary([](auto u) { return fabs(u); }, [](double u) { return u < 0 ? -1.0 : 1.0; }, {-1.5, 0.7});
  // At 0 the right derivative is taken, for +0 and -0 alike; the value is fabs of the value.
  const Dual<1> r = abs(-Dual<1>::variable(0.0, 0));
  EXPECT_EQ(r.v, 0.0);
  EXPECT_FALSE(std::signbit(r.v));
  EXPECT_EQ(r.d[0], -1.0);
}

TEST(Dual, Hypot) {
  check_binary([](auto a, auto b) { return hypot(a, b); },
               [](double a, double b) { return a / std::sqrt(a * a + b * b); },
               [](double a, double b) { return b / std::sqrt(a * a + b * b); }, {{3.0, 4.0}, {-1.0, 0.5}, {0.2, -2.0}});
}

TEST(Dual, HypotMixedWithDouble) {
  check_unary([](auto u) { return hypot(u, 1.5); }, [](double u) { return u / std::sqrt(u * u + 2.25); },
              {-2.0, 0.5, 3.0});
  check_unary([](auto u) { return hypot(1.5, u); }, [](double u) { return u / std::sqrt(u * u + 2.25); },
              {-2.0, 0.5, 3.0});
}

TEST(Dual, PowDualDouble) {
  check_unary([](auto u) { return pow(u, 2.5); }, [](double u) { return 2.5 * std::pow(u, 1.5); }, {0.3, 1.0, 2.2});
  check_unary([](auto u) { return pow(u, -0.5); }, [](double u) { return -0.5 / (u * std::sqrt(u)); }, {0.3, 2.2});
  // Integer exponents work for negative bases.
  check_unary([](auto u) { return pow(u, 3.0); }, [](double u) { return 3.0 * u * u; }, {-1.5, 0.4, 1.2});
  check_unary([](auto u) { return pow(u, 3); }, [](double u) { return 3.0 * u * u; }, {-1.5, 1.2});
}

TEST(Dual, PowDoubleDual) {
  check_unary([](auto u) { return pow(1.7, u); }, [](double u) { return std::pow(1.7, u) * std::log(1.7); },
              {-1.5, 0.0, 2.0});
  check_unary([](auto u) { return pow(0.3, u); }, [](double u) { return std::pow(0.3, u) * std::log(0.3); },
              {-1.5, 0.5});
}

TEST(Dual, PowDualDual) {
  check_binary([](auto a, auto b) { return pow(a, b); }, [](double a, double b) { return b * std::pow(a, b - 1); },
               [](double a, double b) { return std::pow(a, b) * std::log(a); }, {{0.7, 1.5}, {2.0, -0.5}, {1.3, 2.0}});
}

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
  auto chain = [](auto x, auto y, auto z) {
    auto a = sqrt(x * y + z) / (exp(sin(x)) - atan2(y, z));
    auto b = pow(x, 2.5) * hypot(y, z) - cbrt(tanh(z) + 2.0);
    auto c = log(cosh(a) + 1.5) * atan(b) + asin(z / 4.0) - acos(y / 5.0);
    auto d = tan(c / 7.0) + sinh(a * 0.1) + pow(1.3, y) + pow(abs(b) + 0.5, z) / (3.0 - x);
    auto e = 2.0 * d - 1.0 / (1.0 + a * a) + hypot(b, 0.3) + atan2(0.2, x);
    e += a;
    e *= 1.0 + b * b;
    e /= 3.0 + x;
    e -= cos(y);
    return e;
  };
  for (const auto& p : {std::array<double, 3>{0.7, 1.9, 1.1}, std::array<double, 3>{1.3, -0.4, 2.2}}) {
    const double expected = chain(p[0], p[1], p[2]);
    const D3 r = chain(D3::variable(p[0], 0), D3::variable(p[1], 1), D3::variable(p[2], 2));
    EXPECT_EQ(r.v, expected);
    // The derivatives of the chain agree with central differences.
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(r.d[j], fd5(chain, {p[0], p[1], p[2]}, j), 1e-7 * std::max(1.0, std::abs(r.d[j])));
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
