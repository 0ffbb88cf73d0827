// Tests of sens::HyperPair: every rule is exercised through a function of three variables; for
// every pair j <= k the variable x_j is seeded along eps1 and x_k along eps2, and the parts e1,
// e2, e12 are checked against the analytic dF/dx_j, dF/dx_k, d2F/dx_j dx_k (to 1e-14, relative
// to the size of the terms) and against 5-point central differences (e1: of the plain-double
// function; e12: of the hyper-pair e1), to 1e-8. The value part is checked bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <type_traits>
#include <utility>

#include "sens/scalar/eigen_support.hpp"
#include "sens/scalar/hyper_pair.hpp"
#include "sens/scalar/scalar_traits.hpp"

namespace {

using namespace sens;
using HP = HyperPair;

constexpr double kExact = 1e-14;
constexpr double kFd = 1e-8;

::testing::AssertionResult Close(const char* a_expr, const char* e_expr, const char*, double a, double e, double tol) {
  if (std::abs(a - e) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a_expr << " = " << a << " differs from " << e_expr << " = " << e << " by "
                                       << std::abs(a - e) << " > " << tol;
}
#define EXPECT_REL(a, e, rel) EXPECT_PRED_FORMAT3(Close, a, e, (rel)*std::abs(e) + ((e) == 0.0 ? (rel) : 0.0))
#define EXPECT_FD(a, e) EXPECT_PRED_FORMAT3(Close, a, e, kFd* std::max(1.0, std::abs(e)))

using Vec3 = std::array<double, 3>;

template <class F>
double fd5(F f, const Vec3& p, int j) {
  const double h = 1e-3 * std::max(1.0, std::abs(p[j]));
  auto at = [&](double s) {
    Vec3 q = p;
    q[j] += s;
    return f(q[0], q[1], q[2]);
  };
  return (-at(2 * h) + 8 * at(h) - 8 * at(-h) + at(-2 * h)) / (12 * h);
}

struct Expected {
  double g[3], gmag[3];
  double H[3][3], Hmag[3][3];
};

// The hyper-pair variables of the point p for the pair (j, k): x_j along eps1, x_k along eps2.
std::array<HP, 3> seed(const Vec3& p, int j, int k) {
  std::array<HP, 3> x;
  for (int i = 0; i < 3; ++i) x[i] = HP::variable(p[i], i == j, i == k);
  return x;
}

template <class Comp>
void check_against(Comp comp, const Vec3& p, const Expected& e) {
  for (int j = 0; j < 3; ++j) {
    for (int k = j; k < 3; ++k) {
      SCOPED_TRACE(::testing::Message() << "pair (" << j << ", " << k << ")");
      const auto x = seed(p, j, k);
      const HP r = comp(x[0], x[1], x[2]);
      EXPECT_EQ(r.v, comp(p[0], p[1], p[2]));
      EXPECT_PRED_FORMAT3(Close, r.e1, e.g[j], kExact * e.gmag[j]);
      EXPECT_PRED_FORMAT3(Close, r.e2, e.g[k], kExact * e.gmag[k]);
      EXPECT_PRED_FORMAT3(Close, r.e12, e.H[j][k], kExact * e.Hmag[j][k]);
      EXPECT_FD(r.e1, fd5(comp, p, j));
      auto first_j = [&](double a, double b, double c) {
        const auto y = seed({a, b, c}, j, -1);
        return comp(y[0], y[1], y[2]).e1;
      };
      EXPECT_FD(r.e12, fd5(first_j, p, k));
    }
  }
}

// F(x, y, z) = f(u), u = x y + z: g = f' (y, x, 1), H = f'' (y, x, 1)(y, x, 1)^T + f' [xy entry 1].
template <class F, class DF, class D2F>
void check_unary(F f, DF df, D2F d2f, std::initializer_list<double> us) {
  for (double u0 : us) {
    SCOPED_TRACE(::testing::Message() << "u = " << u0);
    const double y = 0.75, z = 0.125, x = (u0 - z) / y;
    const double u = x * y + z;
    const double d1 = df(u), d2 = d2f(u);
    const double ug[3] = {y, x, 1.0};
    Expected e{};
    for (int j = 0; j < 3; ++j) {
      e.g[j] = d1 * ug[j];
      e.gmag[j] = std::abs(e.g[j]);
      for (int k = 0; k < 3; ++k) {
        const double uh = (j + k == 1) ? 1.0 : 0.0;
        e.H[j][k] = d2 * ug[j] * ug[k] + d1 * uh;
        e.Hmag[j][k] = std::abs(d2 * ug[j] * ug[k]) + std::abs(d1 * uh);
      }
    }
    check_against([&](auto X, auto Y, auto Z) { return f(X * Y + Z); }, {x, y, z}, e);
  }
}

struct Partials {
  double fa, fb, faa, fab, fbb;
};

// F(x, y, z) = f(a, b), a = x + z, b = y z (see test_hyper_dual.cpp).
template <class F, class P>
void check_binary(F f, P partials, std::initializer_list<std::pair<double, double>> ab) {
  for (auto [a0, b0] : ab) {
    SCOPED_TRACE(::testing::Message() << "a = " << a0 << ", b = " << b0);
    const double z = 0.625, x = a0 - z, y = b0 / z;
    const double a = x + z, b = y * z;
    const Partials q = partials(a, b);
    const double ag[3] = {1.0, 0.0, 1.0}, bg[3] = {0.0, z, y};
    Expected e{};
    for (int j = 0; j < 3; ++j) {
      e.g[j] = q.fa * ag[j] + q.fb * bg[j];
      e.gmag[j] = std::abs(q.fa * ag[j]) + std::abs(q.fb * bg[j]);
      for (int k = 0; k < 3; ++k) {
        const double bh = (j + k == 3 && j != k) ? 1.0 : 0.0;
        const double t[4] = {q.faa * ag[j] * ag[k], q.fab * (ag[j] * bg[k] + ag[k] * bg[j]), q.fbb * bg[j] * bg[k],
                             q.fb * bh};
        e.H[j][k] = t[0] + t[1] + t[2] + t[3];
        e.Hmag[j][k] = std::abs(t[0]) + std::abs(t[1]) + std::abs(t[2]) + std::abs(t[3]);
      }
    }
    check_against([&](auto X, auto Y, auto Z) { return f(X + Z, Y * Z); }, {x, y, z}, e);
  }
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

// ---- arithmetic ---------------------------------------------------------------------------

TEST(HyperPair, UnaryPlusMinus) {
  check_unary([](auto u) { return +u; }, [](double) { return 1.0; }, [](double) { return 0.0; }, {-1.5, 0.5});
  check_unary([](auto u) { return -u; }, [](double) { return -1.0; }, [](double) { return 0.0; }, {-1.5, 0.5});
}

TEST(HyperPair, Add) {
  check_binary([](auto a, auto b) { return a + b; },
               [](double, double) {
                 return Partials{1, 1, 0, 0, 0};
               },
               {{0.5, 1.5}, {-2.0, 3.0}});
}

TEST(HyperPair, Subtract) {
  check_binary([](auto a, auto b) { return a - b; },
               [](double, double) {
                 return Partials{1, -1, 0, 0, 0};
               },
               {{0.5, 1.5}, {-2.0, 3.0}});
}

TEST(HyperPair, Multiply) {
  check_binary([](auto a, auto b) { return a * b; },
               [](double a, double b) {
                 return Partials{b, a, 0, 1, 0};
               },
               {{0.5, 1.5}, {-2.0, 3.0}});
}

TEST(HyperPair, Divide) {
  check_binary([](auto a, auto b) { return a / b; },
               [](double a, double b) {
                 return Partials{1 / b, -a / (b * b), 0, -1 / (b * b), 2 * a / (b * b * b)};
               },
               {{0.5, 1.5}, {-2.0, 3.0}, {1.0, -0.7}});
}

TEST(HyperPair, MixedWithDouble) {
  auto one = [](double) { return 1.0; };
  auto zero = [](double) { return 0.0; };
  check_unary([](auto u) { return u + 2.5; }, one, zero, {-1.5, 0.5});
  check_unary([](auto u) { return 2.5 + u; }, one, zero, {-1.5, 0.5});
  check_unary([](auto u) { return u - 2.5; }, one, zero, {-1.5, 0.5});
  check_unary([](auto u) { return 2.5 - u; }, [](double) { return -1.0; }, zero, {-1.5, 0.5});
  check_unary([](auto u) { return u * 2.5; }, [](double) { return 2.5; }, zero, {-1.5, 0.5});
  check_unary([](auto u) { return 2.5 * u; }, [](double) { return 2.5; }, zero, {-1.5, 0.5});
  check_unary([](auto u) { return u / 2.5; }, [](double) { return 0.4; }, zero, {-1.5, 0.5});
  check_unary([](auto u) { return 2.5 / u; }, [](double u) { return -2.5 / (u * u); },
              [](double u) { return 5.0 / (u * u * u); }, {-1.5, 0.5});
}

TEST(HyperPair, CompoundAssignment) {
  const HP a(1.5, 0.5, -1.0, 0.25);
  const HP b(-2.0, 0.75, 2.0, -0.5);
  auto same = [](const HP& p, const HP& q) {
    EXPECT_EQ(p.v, q.v);
    EXPECT_EQ(p.e1, q.e1);
    EXPECT_EQ(p.e2, q.e2);
    EXPECT_EQ(p.e12, q.e12);
  };
  HP r = a;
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

TEST(HyperPair, Comparisons) {
  const HP a = HP::variable(1.0, true, false);
  const HP b(2.0, -7.0, 3.0, 1.0);
  EXPECT_TRUE(a < b);
  EXPECT_TRUE(b > a);
  EXPECT_TRUE(a <= b);
  EXPECT_TRUE(b >= a);
  EXPECT_TRUE(a == HP(1.0));
  EXPECT_TRUE(a != b);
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
  EXPECT_FALSE(b < a);
}

// ---- elementary functions -----------------------------------------------------------------

TEST(HyperPair, Sqrt) {
  check_unary([](auto u) { return sqrt(u); }, [](double u) { return 0.5 / std::sqrt(u); },
              [](double u) { return -0.25 / (u * std::sqrt(u)); }, {0.3, 1.0, 2.5, 40.0});
}

TEST(HyperPair, Cbrt) {
  check_unary([](auto u) { return cbrt(u); }, [](double u) { return std::pow(std::cbrt(u), -2.0) / 3.0; },
              [](double u) { return -2.0 / 9.0 * std::pow(std::cbrt(u), -5.0); }, {-2.0, 0.3, 1.0, 8.5});
}

TEST(HyperPair, Exp) {
  auto e = [](double u) { return std::exp(u); };
  check_unary([](auto u) { return exp(u); }, e, e, {-1.5, 0.0, 0.7, 2.0});
}

TEST(HyperPair, Log) {
  check_unary([](auto u) { return log(u); }, [](double u) { return 1.0 / u; }, [](double u) { return -1.0 / (u * u); },
              {0.3, 1.0, 2.5, 10.0});
}

TEST(HyperPair, Sin) {
  check_unary([](auto u) { return sin(u); }, [](double u) { return std::cos(u); },
              [](double u) { return -std::sin(u); }, {-2.0, 0.2, 0.7, 3.0});
}

TEST(HyperPair, Cos) {
  check_unary([](auto u) { return cos(u); }, [](double u) { return -std::sin(u); },
              [](double u) { return -std::cos(u); }, {-2.0, 0.4, 0.7, 3.0});
}

TEST(HyperPair, Tan) {
  check_unary([](auto u) { return tan(u); }, [](double u) { return 1.0 / (std::cos(u) * std::cos(u)); },
              [](double u) { return 2.0 * std::sin(u) / std::pow(std::cos(u), 3.0); }, {-1.0, 0.2, 0.7, 1.2});
}

TEST(HyperPair, Asin) {
  check_unary([](auto u) { return asin(u); }, [](double u) { return 1.0 / std::sqrt((1.0 - u) * (1.0 + u)); },
              [](double u) { return u / std::pow((1.0 - u) * (1.0 + u), 1.5); }, {-0.8, 0.1, 0.3, 0.7});
}

TEST(HyperPair, Acos) {
  check_unary([](auto u) { return acos(u); }, [](double u) { return -1.0 / std::sqrt((1.0 - u) * (1.0 + u)); },
              [](double u) { return -u / std::pow((1.0 - u) * (1.0 + u), 1.5); }, {-0.8, 0.1, 0.3, 0.7});
}

TEST(HyperPair, Atan) {
  check_unary([](auto u) { return atan(u); }, [](double u) { return 1.0 / (1.0 + u * u); },
              [](double u) { return -2.0 * u / ((1.0 + u * u) * (1.0 + u * u)); }, {-3.0, 0.1, 0.3, 1.7});
}

Partials atan2_partials(double a, double b) {
  const double r2 = a * a + b * b;
  return Partials{b / r2, -a / r2, -2 * a * b / (r2 * r2), (a * a - b * b) / (r2 * r2), 2 * a * b / (r2 * r2)};
}

TEST(HyperPair, Atan2) {
  check_binary([](auto a, auto b) { return atan2(a, b); }, atan2_partials,
               {{1.0, 2.0}, {1.0, -2.0}, {-1.0, -2.0}, {-1.0, 2.0}, {0.5, 0.1}});
}

TEST(HyperPair, Atan2MixedWithDouble) {
  for (double x : {2.0, -2.0}) {
    check_unary([x](auto u) { return atan2(u, x); }, [x](double u) { return atan2_partials(u, x).fa; },
                [x](double u) { return atan2_partials(u, x).faa; }, {-1.0, 1.0});
  }
  for (double y : {1.0, -1.0}) {
    check_unary([y](auto u) { return atan2(y, u); }, [y](double u) { return atan2_partials(y, u).fb; },
                [y](double u) { return atan2_partials(y, u).fbb; }, {-2.0, 2.0});
  }
}

TEST(HyperPair, Sinh) {
  check_unary([](auto u) { return sinh(u); }, [](double u) { return std::cosh(u); },
              [](double u) { return std::sinh(u); }, {-1.5, 0.2, 0.7, 2.0});
}

TEST(HyperPair, Cosh) {
  check_unary([](auto u) { return cosh(u); }, [](double u) { return std::sinh(u); },
              [](double u) { return std::cosh(u); }, {-1.5, 0.3, 0.7, 2.0});
}

TEST(HyperPair, Tanh) {
  check_unary([](auto u) { return tanh(u); }, [](double u) { return 1.0 / (std::cosh(u) * std::cosh(u)); },
              [](double u) { return -2.0 * std::sinh(u) / std::pow(std::cosh(u), 3.0); }, {-1.2, 0.1, 0.3, 0.9});
}

TEST(HyperPair, Abs) {
  auto sign = [](double u) { return u < 0 ? -1.0 : 1.0; };
  auto zero = [](double) { return 0.0; };
  check_unary([](auto u) { return abs(u); }, sign, zero, {-1.5, -0.2, 0.7});
  check_unary([](auto u) { return fabs(u); }, sign, zero, {-1.5, 0.7});
}

Partials hypot_partials(double a, double b) {
  const double r = std::sqrt(a * a + b * b), r3 = r * r * r;
  return Partials{a / r, b / r, b * b / r3, -a * b / r3, a * a / r3};
}

TEST(HyperPair, Hypot) {
  check_binary([](auto a, auto b) { return hypot(a, b); }, hypot_partials, {{3.0, 4.0}, {-1.0, 0.5}, {0.2, -2.0}});
}

TEST(HyperPair, HypotMixedWithDouble) {
  check_unary([](auto u) { return hypot(u, 1.5); }, [](double u) { return hypot_partials(u, 1.5).fa; },
              [](double u) { return hypot_partials(u, 1.5).faa; }, {-2.0, 0.5, 3.0});
  check_unary([](auto u) { return hypot(1.5, u); }, [](double u) { return hypot_partials(1.5, u).fb; },
              [](double u) { return hypot_partials(1.5, u).fbb; }, {-2.0, 0.5, 3.0});
}

TEST(HyperPair, PowHyperPairDouble) {
  check_unary([](auto u) { return pow(u, 2.5); }, [](double u) { return 2.5 * std::pow(u, 1.5); },
              [](double u) { return 3.75 * std::sqrt(u); }, {0.3, 1.0, 2.2});
  check_unary([](auto u) { return pow(u, -0.5); }, [](double u) { return -0.5 / (u * std::sqrt(u)); },
              [](double u) { return 0.75 / (u * u * std::sqrt(u)); }, {0.3, 2.2});
  check_unary([](auto u) { return pow(u, 3.0); }, [](double u) { return 3.0 * u * u; },
              [](double u) { return 6.0 * u; }, {-1.5, 0.4, 1.2});
}

TEST(HyperPair, PowDoubleHyperPair) {
  for (double b : {1.7, 0.3}) {
    const double l = std::log(b);
    check_unary([b](auto u) { return pow(b, u); }, [b, l](double u) { return std::pow(b, u) * l; },
                [b, l](double u) { return std::pow(b, u) * l * l; }, {-1.5, 0.3, 2.0});
  }
}

TEST(HyperPair, PowHyperPairHyperPair) {
  check_binary([](auto a, auto b) { return pow(a, b); },
               [](double a, double b) {
                 const double f = std::pow(a, b), l = std::log(a);
                 return Partials{b * f / a, f * l, b * (b - 1) * f / (a * a), f / a * (1 + b * l), f * l * l};
               },
               {{0.7, 1.5}, {2.0, -0.5}, {1.3, 2.0}});
}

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
