// Tests of sens::HyperDual: every rule is exercised through a function of three variables and
// its gradient and full Hessian (all j <= k) are checked against the analytic first and second
// derivatives (to 1e-14, relative to the size of the terms) and against 5-point central
// differences: the gradient of the plain-double function, the Hessian of the hyper-dual gradient
// (to 1e-8). The value part is checked bit for bit against the double computation.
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
#include "sens/scalar/hyper_dual.hpp"
#include "sens/scalar/scalar_traits.hpp"

namespace {

using namespace sens;
using H3 = HyperDual<3>;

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

// 5-point central difference of f(x, y, z) in coordinate j.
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

// Expected gradient and Hessian of a test function, with the size of the terms each entry sums
// (the scale of its rounding error).
struct Expected {
  double g[3], gmag[3];
  double H[3][3], Hmag[3][3];
};

// Evaluates comp on H3 at p and checks value, gradient and Hessian against e and against central
// differences (gradient: of the double function; Hessian: of the hyper-dual gradient).
template <class Comp>
void check_against(Comp comp, const Vec3& p, const Expected& e) {
  const H3 r = comp(H3::variable(p[0], 0), H3::variable(p[1], 1), H3::variable(p[2], 2));
  EXPECT_EQ(r.v, comp(p[0], p[1], p[2]));
  for (int j = 0; j < 3; ++j) {
    EXPECT_PRED_FORMAT3(Close, r.g[j], e.g[j], kExact * e.gmag[j]);
    EXPECT_FD(r.g[j], fd5(comp, p, j));
    for (int k = j; k < 3; ++k) {
      SCOPED_TRACE(::testing::Message() << "H(" << j << ", " << k << ")");
      EXPECT_PRED_FORMAT3(Close, r.hess(j, k), e.H[j][k], kExact * e.Hmag[j][k]);
      EXPECT_EQ(r.hess(k, j), r.hess(j, k));
      auto grad_j = [&](double x, double y, double z) {
        return comp(H3::variable(x, 0), H3::variable(y, 1), H3::variable(z, 2)).g[j];
      };
      EXPECT_FD(r.hess(j, k), fd5(grad_j, p, k));
    }
  }
}

// A unary rule through F(x, y, z) = f(u), u = x y + z, at points where u takes each value in us:
//   g = f' (y, x, 1),
//   H = f'' (y, x, 1)(y, x, 1)^T + f' [xy entry 1].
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
        const double uh = (j + k == 1) ? 1.0 : 0.0;  // d2u/dx dy = 1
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

// A binary rule through F(x, y, z) = f(a, b), a = x + z, b = y z, at points where (a, b) takes each
// value in ab. With a' = (1, 0, 1), b' = (0, z, y) and b'' = [yz entry 1]:
//   g = fa a' + fb b',  H = faa a'a'^T + fab (a'b'^T + b'a'^T) + fbb b'b'^T + fb b''.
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
        const double bh = (j + k == 3 && j != k) ? 1.0 : 0.0;  // d2b/dy dz = 1
        const double t[4] = {q.faa * ag[j] * ag[k], q.fab * (ag[j] * bg[k] + ag[k] * bg[j]), q.fbb * bg[j] * bg[k],
                             q.fb * bh};
        e.H[j][k] = t[0] + t[1] + t[2] + t[3];
        e.Hmag[j][k] = std::abs(t[0]) + std::abs(t[1]) + std::abs(t[2]) + std::abs(t[3]);
      }
    }
    check_against([&](auto X, auto Y, auto Z) { return f(X + Z, Y * Z); }, {x, y, z}, e);
  }
}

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

// ---- arithmetic ---------------------------------------------------------------------------

TEST(HyperDual, UnaryPlusMinus) {
  check_unary([](auto u) { return +u; }, [](double) { return 1.0; }, [](double) { return 0.0; }, {-1.5, 0.5});
  check_unary([](auto u) { return -u; }, [](double) { return -1.0; }, [](double) { return 0.0; }, {-1.5, 0.5});
}

TEST(HyperDual, Add) {
  check_binary([](auto a, auto b) { return a + b; },
               [](double, double) {
                 return Partials{1, 1, 0, 0, 0};
               },
               {{0.5, 1.5}, {-2.0, 3.0}});
}

TEST(HyperDual, Subtract) {
  check_binary([](auto a, auto b) { return a - b; },
               [](double, double) {
                 return Partials{1, -1, 0, 0, 0};
               },
               {{0.5, 1.5}, {-2.0, 3.0}});
}

TEST(HyperDual, Multiply) {
  check_binary([](auto a, auto b) { return a * b; },
               [](double a, double b) {
                 return Partials{b, a, 0, 1, 0};
               },
               {{0.5, 1.5}, {-2.0, 3.0}});
}

TEST(HyperDual, Divide) {
  check_binary([](auto a, auto b) { return a / b; },
               [](double a, double b) {
                 return Partials{1 / b, -a / (b * b), 0, -1 / (b * b), 2 * a / (b * b * b)};
               },
               {{0.5, 1.5}, {-2.0, 3.0}, {1.0, -0.7}});
}

TEST(HyperDual, MixedWithDouble) {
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

TEST(HyperDual, CompoundAssignment) {
  const H3 a = H3::variable(1.5, 0) * H3::variable(-0.5, 1);
  const H3 b = H3::variable(2.0, 2) * H3::variable(0.25, 0);
  auto same = [](const H3& p, const H3& q) {
    EXPECT_EQ(p.v, q.v);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(p.g[j], q.g[j]);
    for (int i = 0; i < H3::hess_size; ++i) EXPECT_EQ(p.h[i], q.h[i]);
  };
  H3 r = a;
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

TEST(HyperDual, Comparisons) {
  H3 a = H3::variable(1.0, 0);
  H3 b(2.0);
  b.h[3] = -7.0;
  EXPECT_TRUE(a < b);
  EXPECT_TRUE(b > a);
  EXPECT_TRUE(a <= b);
  EXPECT_TRUE(b >= a);
  EXPECT_TRUE(a == H3(1.0));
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
  EXPECT_FALSE(a > 1.0);
}

// ---- elementary functions -----------------------------------------------------------------

TEST(HyperDual, Sqrt) {
  check_unary([](auto u) { return sqrt(u); }, [](double u) { return 0.5 / std::sqrt(u); },
              [](double u) { return -0.25 / (u * std::sqrt(u)); }, {0.3, 1.0, 2.5, 40.0});
}

TEST(HyperDual, Cbrt) {
  check_unary([](auto u) { return cbrt(u); }, [](double u) { return std::pow(std::cbrt(u), -2.0) / 3.0; },
              [](double u) { return -2.0 / 9.0 * std::pow(std::cbrt(u), -5.0); }, {-2.0, 0.3, 1.0, 8.5});
}

TEST(HyperDual, Exp) {
  auto e = [](double u) { return std::exp(u); };
  check_unary([](auto u) { return exp(u); }, e, e, {-1.5, 0.0, 0.7, 2.0});
}

TEST(HyperDual, Log) {
  check_unary([](auto u) { return log(u); }, [](double u) { return 1.0 / u; }, [](double u) { return -1.0 / (u * u); },
              {0.3, 1.0, 2.5, 10.0});
}

TEST(HyperDual, Sin) {
  check_unary([](auto u) { return sin(u); }, [](double u) { return std::cos(u); },
              [](double u) { return -std::sin(u); }, {-2.0, 0.2, 0.7, 3.0});
}

TEST(HyperDual, Cos) {
  check_unary([](auto u) { return cos(u); }, [](double u) { return -std::sin(u); },
              [](double u) { return -std::cos(u); }, {-2.0, 0.4, 0.7, 3.0});
}

TEST(HyperDual, Tan) {
  check_unary([](auto u) { return tan(u); }, [](double u) { return 1.0 / (std::cos(u) * std::cos(u)); },
              [](double u) { return 2.0 * std::sin(u) / std::pow(std::cos(u), 3.0); }, {-1.0, 0.2, 0.7, 1.2});
}

TEST(HyperDual, Asin) {
  check_unary([](auto u) { return asin(u); }, [](double u) { return 1.0 / std::sqrt((1.0 - u) * (1.0 + u)); },
              [](double u) { return u / std::pow((1.0 - u) * (1.0 + u), 1.5); }, {-0.8, 0.1, 0.3, 0.7});
}

TEST(HyperDual, Acos) {
  check_unary([](auto u) { return acos(u); }, [](double u) { return -1.0 / std::sqrt((1.0 - u) * (1.0 + u)); },
              [](double u) { return -u / std::pow((1.0 - u) * (1.0 + u), 1.5); }, {-0.8, 0.1, 0.3, 0.7});
}

TEST(HyperDual, Atan) {
  check_unary([](auto u) { return atan(u); }, [](double u) { return 1.0 / (1.0 + u * u); },
              [](double u) { return -2.0 * u / ((1.0 + u * u) * (1.0 + u * u)); }, {-3.0, 0.1, 0.3, 1.7});
}

Partials atan2_partials(double a, double b) {
  const double r2 = a * a + b * b;
  return Partials{b / r2, -a / r2, -2 * a * b / (r2 * r2), (a * a - b * b) / (r2 * r2), 2 * a * b / (r2 * r2)};
}

TEST(HyperDual, Atan2) {
  // All four quadrants (a is the y argument, b the x argument).
  check_binary([](auto a, auto b) { return atan2(a, b); }, atan2_partials,
               {{1.0, 2.0}, {1.0, -2.0}, {-1.0, -2.0}, {-1.0, 2.0}, {0.5, 0.1}});
}

TEST(HyperDual, Atan2MixedWithDouble) {
  for (double x : {2.0, -2.0}) {
    check_unary([x](auto u) { return atan2(u, x); }, [x](double u) { return atan2_partials(u, x).fa; },
                [x](double u) { return atan2_partials(u, x).faa; }, {-1.0, 1.0});
  }
  for (double y : {1.0, -1.0}) {
    check_unary([y](auto u) { return atan2(y, u); }, [y](double u) { return atan2_partials(y, u).fb; },
                [y](double u) { return atan2_partials(y, u).fbb; }, {-2.0, 2.0});
  }
}

TEST(HyperDual, Sinh) {
  check_unary([](auto u) { return sinh(u); }, [](double u) { return std::cosh(u); },
              [](double u) { return std::sinh(u); }, {-1.5, 0.2, 0.7, 2.0});
}

TEST(HyperDual, Cosh) {
  check_unary([](auto u) { return cosh(u); }, [](double u) { return std::sinh(u); },
              [](double u) { return std::cosh(u); }, {-1.5, 0.3, 0.7, 2.0});
}

TEST(HyperDual, Tanh) {
  check_unary([](auto u) { return tanh(u); }, [](double u) { return 1.0 / (std::cosh(u) * std::cosh(u)); },
              [](double u) { return -2.0 * std::sinh(u) / std::pow(std::cosh(u), 3.0); }, {-1.2, 0.1, 0.3, 0.9});
}

TEST(HyperDual, Abs) {
  auto sign = [](double u) { return u < 0 ? -1.0 : 1.0; };
  auto zero = [](double) { return 0.0; };
  check_unary([](auto u) { return abs(u); }, sign, zero, {-1.5, -0.2, 0.7});
  check_unary([](auto u) { return fabs(u); }, sign, zero, {-1.5, 0.7});
}

Partials hypot_partials(double a, double b) {
  const double r = std::sqrt(a * a + b * b), r3 = r * r * r;
  return Partials{a / r, b / r, b * b / r3, -a * b / r3, a * a / r3};
}

TEST(HyperDual, Hypot) {
  check_binary([](auto a, auto b) { return hypot(a, b); }, hypot_partials, {{3.0, 4.0}, {-1.0, 0.5}, {0.2, -2.0}});
}

TEST(HyperDual, HypotMixedWithDouble) {
  check_unary([](auto u) { return hypot(u, 1.5); }, [](double u) { return hypot_partials(u, 1.5).fa; },
              [](double u) { return hypot_partials(u, 1.5).faa; }, {-2.0, 0.5, 3.0});
  check_unary([](auto u) { return hypot(1.5, u); }, [](double u) { return hypot_partials(1.5, u).fb; },
              [](double u) { return hypot_partials(1.5, u).fbb; }, {-2.0, 0.5, 3.0});
}

TEST(HyperDual, PowHyperDualDouble) {
  check_unary([](auto u) { return pow(u, 2.5); }, [](double u) { return 2.5 * std::pow(u, 1.5); },
              [](double u) { return 3.75 * std::sqrt(u); }, {0.3, 1.0, 2.2});
  check_unary([](auto u) { return pow(u, -0.5); }, [](double u) { return -0.5 / (u * std::sqrt(u)); },
              [](double u) { return 0.75 / (u * u * std::sqrt(u)); }, {0.3, 2.2});
  check_unary([](auto u) { return pow(u, 3.0); }, [](double u) { return 3.0 * u * u; },
              [](double u) { return 6.0 * u; }, {-1.5, 0.4, 1.2});
}

TEST(HyperDual, PowDoubleHyperDual) {
  for (double b : {1.7, 0.3}) {
    const double l = std::log(b);
    check_unary([b](auto u) { return pow(b, u); }, [b, l](double u) { return std::pow(b, u) * l; },
                [b, l](double u) { return std::pow(b, u) * l * l; }, {-1.5, 0.3, 2.0});
  }
}

TEST(HyperDual, PowHyperDualHyperDual) {
  check_binary([](auto a, auto b) { return pow(a, b); },
               [](double a, double b) {
                 const double f = std::pow(a, b), l = std::log(a);
                 return Partials{b * f / a, f * l, b * (b - 1) * f / (a * a), f / a * (1 + b * l), f * l * l};
               },
               {{0.7, 1.5}, {2.0, -0.5}, {1.3, 2.0}});
}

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
