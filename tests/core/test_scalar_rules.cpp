// The rules that Dual<3>, HyperDual<3> and HyperPair share, written once as typed tests: every
// operation and elementary function is exercised through a function F of three variables, its
// value checked bit for bit against the double computation, its first derivatives (and, for the
// second-order scalars, its second derivatives) against the analytic ones (to 1e-14, relative to
// the size of the terms) and against 5-point central differences (to 1e-8): first derivatives of
// the plain-double F, second derivatives of the scalar's own first derivative.
//
// A small adaptor per scalar kind says how to seed the variables and where the derivatives are:
//   Dual<3>       one evaluation, every variable along its own direction: the gradient d[j];
//   HyperDual<3>  one evaluation: the gradient g[j] and the full Hessian hess(j, k) (symmetric);
//   HyperPair     one evaluation per pair j <= k, x_j along eps1 and x_k along eps2:
//                 e1 = dF/dx_j, e2 = dF/dx_k, e12 = d2F/dx_j dx_k.
// What only one kind has (its storage, the pow edge cases, the Eigen glue, ...) is tested in
// test_dual.cpp, test_hyper_dual.cpp and test_hyper_pair.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <numbers>
#include <tuple>
#include <utility>
#include <vector>

#include "scalar_test_support.hpp"
#include "sens/scalar/dual.hpp"
#include "sens/scalar/hyper_dual.hpp"
#include "sens/scalar/hyper_pair.hpp"

namespace {

using namespace sens;
using namespace sens_test::scalar;
using sens_test::near_abs;

// Which variables an evaluation seeds: for HyperPair x_j along eps1 and x_k along eps2 (-1: none);
// Dual and HyperDual seed every variable along its own direction and ignore it.
struct Seeding {
  int j = -1, k = -1;
};

using Gradient = std::vector<std::pair<int, double>>;       // (variable, dF/dx_variable)
using Hessian = std::vector<std::tuple<int, int, double>>;  // (j, k, d2F/dx_j dx_k), j <= k

// The adaptor of a scalar kind S: how to seed the variables, where the derivatives are.
template <class S>
struct Kind;

// Dual and HyperDual: one evaluation, every variable along its own direction.
template <class S>
struct OneEvaluationKind {
  using Scalar = S;
  static std::vector<Seeding> seedings() { return {Seeding{}}; }
  static Scalar variable(double v, int i, Seeding) { return Scalar::variable(v, i); }
  // A number with derivative parts in several directions (for CompoundAssignment).
  static Scalar sample_a() { return Scalar::variable(1.5, 0) * Scalar::variable(-0.5, 1); }
};

template <>
struct Kind<Dual<3>> : OneEvaluationKind<Dual<3>> {
  static constexpr const char* name = "Dual";
  static Gradient gradient(const Scalar& r, Seeding) { return {{0, r.d[0]}, {1, r.d[1]}, {2, r.d[2]}}; }
  static Hessian hessian(const Scalar&, Seeding) { return {}; }
  static void expect_symmetric(const Scalar&, int, int) {}
  // Every part, for bit-for-bit comparisons.
  static std::vector<double> parts(const Scalar& r) { return {r.v, r.d[0], r.d[1], r.d[2]}; }
  // A second number for CompoundAssignment, and a constant with stray derivative parts.
  static Scalar sample_b() { return Scalar::variable(2.0, 2) + Scalar::variable(0.25, 0); }
  static Scalar with_stray_parts(double v) {
    Scalar b(v);
    b.d[1] = -7.0;
    return b;
  }
};

template <>
struct Kind<HyperDual<3>> : OneEvaluationKind<HyperDual<3>> {
  static constexpr const char* name = "HyperDual";
  static Gradient gradient(const Scalar& r, Seeding) { return {{0, r.g[0]}, {1, r.g[1]}, {2, r.g[2]}}; }
  static Hessian hessian(const Scalar& r, Seeding) {
    Hessian h;
    for (int j = 0; j < 3; ++j)
      for (int k = j; k < 3; ++k) h.emplace_back(j, k, r.hess(j, k));
    return h;
  }
  static void expect_symmetric(const Scalar& r, int j, int k) { EXPECT_EQ(r.hess(k, j), r.hess(j, k)); }
  static std::vector<double> parts(const Scalar& r) {
    std::vector<double> p = {r.v, r.g[0], r.g[1], r.g[2]};
    p.insert(p.end(), std::begin(r.h), std::end(r.h));
    return p;
  }
  static Scalar sample_b() { return Scalar::variable(2.0, 2) * Scalar::variable(0.25, 0); }
  static Scalar with_stray_parts(double v) {
    Scalar b(v);
    b.h[3] = -7.0;
    return b;
  }
};

template <>
struct Kind<HyperPair> {
  using Scalar = HyperPair;
  static constexpr const char* name = "HyperPair";
  static std::vector<Seeding> seedings() {
    std::vector<Seeding> s;
    for (int j = 0; j < 3; ++j)
      for (int k = j; k < 3; ++k) s.push_back({j, k});
    return s;
  }
  static Scalar variable(double v, int i, Seeding s) { return Scalar::variable(v, i == s.j, i == s.k); }
  static Gradient gradient(const Scalar& r, Seeding s) {
    Gradient g;
    if (s.j >= 0) g.emplace_back(s.j, r.e1);
    if (s.k >= 0) g.emplace_back(s.k, r.e2);
    return g;
  }
  static Hessian hessian(const Scalar& r, Seeding s) {
    if (s.j < 0 || s.k < 0) return {};
    return {{s.j, s.k, r.e12}};
  }
  static void expect_symmetric(const Scalar&, int, int) {}
  static std::vector<double> parts(const Scalar& r) { return {r.v, r.e1, r.e2, r.e12}; }
  static Scalar sample_a() { return Scalar(1.5, 0.5, -1.0, 0.25); }
  static Scalar sample_b() { return Scalar(-2.0, 0.75, 2.0, -0.5); }
  static Scalar with_stray_parts(double v) { return Scalar(v, -7.0, 3.0, 1.0); }
};

// comp at p, seeded as s.
template <class K, class Comp>
typename K::Scalar evaluate(Comp comp, const Vec3& p, Seeding s) {
  return comp(K::variable(p[0], 0, s), K::variable(p[1], 1, s), K::variable(p[2], 2, s));
}

// dF/dx_j of an evaluation seeded as s (s must give it).
template <class K>
double first_derivative(const typename K::Scalar& r, Seeding s, int j) {
  for (const auto& [i, d] : K::gradient(r, s))
    if (i == j) return d;
  ADD_FAILURE() << K::name << ": the seeding (" << s.j << ", " << s.k << ") gives no d/dx_" << j;
  return std::numeric_limits<double>::quiet_NaN();
}

// Expected gradient and Hessian of a test function, with the size of the terms each entry sums
// (the scale of its rounding error).
struct Expected {
  double g[3], gmag[3];
  double H[3][3], Hmag[3][3];
};

// Evaluates comp at p with every seeding of the kind and checks what each evaluation gives against
// e and against central differences.
template <class K, class Comp>
void check_against(Comp comp, const Vec3& p, const Expected& e) {
  for (const Seeding s : K::seedings()) {
    SCOPED_TRACE(::testing::Message() << K::name << " seeding (" << s.j << ", " << s.k << ")");
    const auto r = evaluate<K>(comp, p, s);
    EXPECT_EQ(r.v, comp(p[0], p[1], p[2]));
    for (const auto& [j, d] : K::gradient(r, s)) {
      SCOPED_TRACE(::testing::Message() << "dF/dx_" << j);
      EXPECT_PRED_FORMAT3(near_abs, d, e.g[j], kExact * e.gmag[j]);
      EXPECT_FD(d, fd5(comp, p, j));
    }
    for (const auto& [j, k, h] : K::hessian(r, s)) {
      SCOPED_TRACE(::testing::Message() << "H(" << j << ", " << k << ")");
      EXPECT_PRED_FORMAT3(near_abs, h, e.H[j][k], kExact * e.Hmag[j][k]);
      K::expect_symmetric(r, j, k);
      // Central differences in x_k of the kind's own dF/dx_j.
      const Seeding along_j{j, -1};
      auto first_j = [&](double x, double y, double z) {
        return first_derivative<K>(evaluate<K>(comp, {x, y, z}, along_j), along_j, j);
      };
      EXPECT_FD(h, fd5(first_j, p, k));
    }
  }
}

// A unary rule f, with f' and f'', through F(x, y, z) = f(u), u = x y + z, at points where u takes
// each value in us:
//   g = f' (y, x, 1),
//   H = f'' (y, x, 1)(y, x, 1)^T + f' [xy entry 1].
template <class S, class F, class DF, class D2F>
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
    check_against<Kind<S>>([&](auto X, auto Y, auto Z) { return f(X * Y + Z); }, {x, y, z}, e);
  }
}

struct Partials {
  double fa, fb, faa, fab, fbb;
};

// A binary rule f(a, b) through F(x, y, z) = f(a, b), a = x + z, b = y z, at points where (a, b)
// takes each value in ab. With a' = (1, 0, 1), b' = (0, z, y) and b'' = [yz entry 1]:
//   g = fa a' + fb b',  H = faa a'a'^T + fab (a'b'^T + b'a'^T) + fbb b'b'^T + fb b''.
template <class S, class F, class P>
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
    check_against<Kind<S>>([&](auto X, auto Y, auto Z) { return f(X + Z, Y * Z); }, {x, y, z}, e);
  }
}

Partials atan2_partials(double a, double b) {
  const double r2 = a * a + b * b;
  return Partials{b / r2, -a / r2, -2 * a * b / (r2 * r2), (a * a - b * b) / (r2 * r2), 2 * a * b / (r2 * r2)};
}

Partials hypot_partials(double a, double b) {
  const double r = std::sqrt(a * a + b * b), r3 = r * r * r;
  return Partials{a / r, b / r, b * b / r3, -a * b / r3, a * a / r3};
}

template <class S>
class ScalarRules : public ::testing::Test {};

// (No name generator: CTest's gtest_discover_tests names typed tests by their type,
// "ScalarRules.Sqrt<sens::HyperPair>", only from gtest's numbered instances.)
using Scalars = ::testing::Types<Dual<3>, HyperDual<3>, HyperPair>;
TYPED_TEST_SUITE(ScalarRules, Scalars);

// ---- arithmetic ---------------------------------------------------------------------------

TYPED_TEST(ScalarRules, UnaryPlusMinus) {
  check_unary<TypeParam>([](auto u) { return +u; }, [](double) { return 1.0; }, [](double) { return 0.0; },
                         {-1.5, 0.5});
  check_unary<TypeParam>([](auto u) { return -u; }, [](double) { return -1.0; }, [](double) { return 0.0; },
                         {-1.5, 0.5});
}

TYPED_TEST(ScalarRules, Add) {
  check_binary<TypeParam>([](auto a, auto b) { return a + b; },
                          [](double, double) {
                            return Partials{1, 1, 0, 0, 0};
                          },
                          {{0.5, 1.5}, {-2.0, 3.0}});
}

TYPED_TEST(ScalarRules, Subtract) {
  check_binary<TypeParam>([](auto a, auto b) { return a - b; },
                          [](double, double) {
                            return Partials{1, -1, 0, 0, 0};
                          },
                          {{0.5, 1.5}, {-2.0, 3.0}});
}

TYPED_TEST(ScalarRules, Multiply) {
  check_binary<TypeParam>([](auto a, auto b) { return a * b; },
                          [](double a, double b) {
                            return Partials{b, a, 0, 1, 0};
                          },
                          {{0.5, 1.5}, {-2.0, 3.0}});
}

TYPED_TEST(ScalarRules, Divide) {
  check_binary<TypeParam>([](auto a, auto b) { return a / b; },
                          [](double a, double b) {
                            return Partials{1 / b, -a / (b * b), 0, -1 / (b * b), 2 * a / (b * b * b)};
                          },
                          {{0.5, 1.5}, {-2.0, 3.0}, {1.0, -0.7}});
}

TYPED_TEST(ScalarRules, MixedWithDouble) {
  using K = Kind<TypeParam>;
  auto one = [](double) { return 1.0; };
  auto zero = [](double) { return 0.0; };
  check_unary<TypeParam>([](auto u) { return u + 2.5; }, one, zero, {-1.5, 0.5});
  check_unary<TypeParam>([](auto u) { return 2.5 + u; }, one, zero, {-1.5, 0.5});
  check_unary<TypeParam>([](auto u) { return u - 2.5; }, one, zero, {-1.5, 0.5});
  check_unary<TypeParam>([](auto u) { return 2.5 - u; }, [](double) { return -1.0; }, zero, {-1.5, 0.5});
  check_unary<TypeParam>([](auto u) { return u * 2.5; }, [](double) { return 2.5; }, zero, {-1.5, 0.5});
  check_unary<TypeParam>([](auto u) { return 2.5 * u; }, [](double) { return 2.5; }, zero, {-1.5, 0.5});
  check_unary<TypeParam>([](auto u) { return u / 2.5; }, [](double) { return 0.4; }, zero, {-1.5, 0.5});
  check_unary<TypeParam>([](auto u) { return 2.5 / u; }, [](double u) { return -2.5 / (u * u); },
                         [](double u) { return 5.0 / (u * u * u); }, {-1.5, 0.5});
  // Integer literals convert to double.
  const Seeding s{0, -1};
  const auto x = K::variable(3.0, 0, s);
  const auto r = 2 * x + 1 - x / 2;
  EXPECT_EQ(r.v, 5.5);
  EXPECT_EQ(first_derivative<K>(r, s, 0), 1.5);
}

TYPED_TEST(ScalarRules, CompoundAssignment) {
  using K = Kind<TypeParam>;
  using S = typename K::Scalar;
  const S a = K::sample_a(), b = K::sample_b();
  auto same = [](const S& p, const S& q) {
    const std::vector<double> pp = K::parts(p), qq = K::parts(q);
    ASSERT_EQ(pp.size(), qq.size());
    for (std::size_t i = 0; i < pp.size(); ++i) EXPECT_EQ(pp[i], qq[i]) << "part " << i;
  };
  S r = a;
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

// Comparisons look at the value part only.
TYPED_TEST(ScalarRules, Comparisons) {
  using K = Kind<TypeParam>;
  using S = typename K::Scalar;
  const S a = K::variable(1.0, 0, Seeding{0, -1});
  const S b = K::with_stray_parts(2.0);
  EXPECT_TRUE(a < b);
  EXPECT_TRUE(b > a);
  EXPECT_TRUE(a <= b);
  EXPECT_TRUE(a <= S(1.0));
  EXPECT_TRUE(b >= a);
  EXPECT_TRUE(a == S(1.0));
  EXPECT_TRUE(a != b);
  EXPECT_FALSE(a == b);
  EXPECT_FALSE(b < a);
  EXPECT_TRUE(a < 1.5);
  EXPECT_TRUE(a > 0.5);
  EXPECT_TRUE(a <= 1.0);
  EXPECT_TRUE(a >= 1.0);
  EXPECT_TRUE(a == 1.0);
  EXPECT_TRUE(a != 2.0);
  EXPECT_FALSE(a < 1.0);
  EXPECT_FALSE(a > 1.0);
  EXPECT_TRUE(0.5 < a);
  EXPECT_TRUE(1.5 > a);
  EXPECT_TRUE(1.0 <= a);
  EXPECT_TRUE(1.0 >= a);
  EXPECT_TRUE(1.0 == a);
  EXPECT_TRUE(2.0 != a);
  EXPECT_FALSE(2.0 < a);
}

// ---- elementary functions -----------------------------------------------------------------
//
// The points of each rule are those the three separate test files used, merged.

TYPED_TEST(ScalarRules, Sqrt) {
  check_unary<TypeParam>([](auto u) { return sqrt(u); }, [](double u) { return 0.5 / std::sqrt(u); },
                         [](double u) { return -0.25 / (u * std::sqrt(u)); }, {0.3, 1.0, 2.5, 40.0});
}

TYPED_TEST(ScalarRules, Cbrt) {
  check_unary<TypeParam>([](auto u) { return cbrt(u); }, [](double u) { return std::pow(std::cbrt(u), -2.0) / 3.0; },
                         [](double u) { return -2.0 / 9.0 * std::pow(std::cbrt(u), -5.0); }, {-2.0, 0.3, 1.0, 8.5});
}

TYPED_TEST(ScalarRules, Exp) {
  auto e = [](double u) { return std::exp(u); };
  check_unary<TypeParam>([](auto u) { return exp(u); }, e, e, {-1.5, 0.0, 0.7, 2.0});
}

TYPED_TEST(ScalarRules, Log) {
  check_unary<TypeParam>([](auto u) { return log(u); }, [](double u) { return 1.0 / u; },
                         [](double u) { return -1.0 / (u * u); }, {0.3, 1.0, 2.5, 10.0});
}

TYPED_TEST(ScalarRules, Sin) {
  check_unary<TypeParam>([](auto u) { return sin(u); }, [](double u) { return std::cos(u); },
                         [](double u) { return -std::sin(u); }, {-2.0, 0.0, 0.2, 0.7, 3.0});
}

TYPED_TEST(ScalarRules, Cos) {
  check_unary<TypeParam>([](auto u) { return cos(u); }, [](double u) { return -std::sin(u); },
                         [](double u) { return -std::cos(u); }, {-2.0, 0.4, 0.7, 3.0});
}

TYPED_TEST(ScalarRules, Tan) {
  check_unary<TypeParam>([](auto u) { return tan(u); }, [](double u) { return 1.0 / (std::cos(u) * std::cos(u)); },
                         [](double u) { return 2.0 * std::sin(u) / std::pow(std::cos(u), 3.0); },
                         {-1.0, 0.0, 0.2, 0.7, 1.2});
}

TYPED_TEST(ScalarRules, Asin) {
  check_unary<TypeParam>([](auto u) { return asin(u); },
                         [](double u) { return 1.0 / std::sqrt((1.0 - u) * (1.0 + u)); },
                         [](double u) { return u / std::pow((1.0 - u) * (1.0 + u), 1.5); }, {-0.8, 0.0, 0.1, 0.3, 0.7});
}

TYPED_TEST(ScalarRules, Acos) {
  check_unary<TypeParam>(
      [](auto u) { return acos(u); }, [](double u) { return -1.0 / std::sqrt((1.0 - u) * (1.0 + u)); },
      [](double u) { return -u / std::pow((1.0 - u) * (1.0 + u), 1.5); }, {-0.8, 0.0, 0.1, 0.3, 0.7});
}

TYPED_TEST(ScalarRules, Atan) {
  check_unary<TypeParam>([](auto u) { return atan(u); }, [](double u) { return 1.0 / (1.0 + u * u); },
                         [](double u) { return -2.0 * u / ((1.0 + u * u) * (1.0 + u * u)); },
                         {-3.0, 0.0, 0.1, 0.3, 1.7});
}

TYPED_TEST(ScalarRules, Atan2) {
  using K = Kind<TypeParam>;
  // All four quadrants (a is the y argument, b the x argument), and close to the positive x axis.
  check_binary<TypeParam>([](auto a, auto b) { return atan2(a, b); }, atan2_partials,
                          {{1.0, 2.0}, {1.0, -2.0}, {-1.0, -2.0}, {-1.0, 2.0}, {0.3, 0.0001}, {0.5, 0.1}});
  // The angle itself in each quadrant, with y and x the variables 0 and 1.
  const double q[4][2] = {{1.0, 2.0}, {1.0, -2.0}, {-1.0, -2.0}, {-1.0, 2.0}};
  const double t = std::atan(0.5), pi = std::numbers::pi;
  const double angle[4] = {t, pi - t, -pi + t, -t};
  const Seeding s{0, 1};
  for (int i = 0; i < 4; ++i) {
    const auto r = atan2(K::variable(q[i][0], 0, s), K::variable(q[i][1], 1, s));
    EXPECT_NEAR(r.v, angle[i], 4e-16 * std::numbers::pi);
    EXPECT_REL(first_derivative<K>(r, s, 0), q[i][1] / 5.0, kExact);
    EXPECT_REL(first_derivative<K>(r, s, 1), -q[i][0] / 5.0, kExact);
  }
}

TYPED_TEST(ScalarRules, Atan2MixedWithDouble) {
  for (double x : {2.0, -2.0}) {
    check_unary<TypeParam>([x](auto u) { return atan2(u, x); }, [x](double u) { return atan2_partials(u, x).fa; },
                           [x](double u) { return atan2_partials(u, x).faa; }, {-1.0, 1.0});
  }
  for (double y : {1.0, -1.0}) {
    check_unary<TypeParam>([y](auto u) { return atan2(y, u); }, [y](double u) { return atan2_partials(y, u).fb; },
                           [y](double u) { return atan2_partials(y, u).fbb; }, {-2.0, 2.0});
  }
}

TYPED_TEST(ScalarRules, Sinh) {
  check_unary<TypeParam>([](auto u) { return sinh(u); }, [](double u) { return std::cosh(u); },
                         [](double u) { return std::sinh(u); }, {-1.5, 0.0, 0.2, 0.7, 2.0});
}

TYPED_TEST(ScalarRules, Cosh) {
  check_unary<TypeParam>([](auto u) { return cosh(u); }, [](double u) { return std::sinh(u); },
                         [](double u) { return std::cosh(u); }, {-1.5, 0.3, 0.7, 2.0});
}

TYPED_TEST(ScalarRules, Tanh) {
  check_unary<TypeParam>([](auto u) { return tanh(u); }, [](double u) { return 1.0 / (std::cosh(u) * std::cosh(u)); },
                         [](double u) { return -2.0 * std::sinh(u) / std::pow(std::cosh(u), 3.0); },
                         {-1.2, 0.0, 0.1, 0.3, 0.9});
}

TYPED_TEST(ScalarRules, Abs) {
  using K = Kind<TypeParam>;
  auto sign = [](double u) { return u < 0 ? -1.0 : 1.0; };
  auto zero = [](double) { return 0.0; };
  check_unary<TypeParam>([](auto u) { return abs(u); }, sign, zero, {-1.5, -0.2, 0.7});
  check_unary<TypeParam>([](auto u) { return fabs(u); }, sign, zero, {-1.5, 0.7});
  // At 0 the right derivative is taken, for +0 and -0 alike; the value is fabs of the value.
  const Seeding s{0, -1};
  const auto r = abs(-K::variable(0.0, 0, s));
  EXPECT_EQ(r.v, 0.0);
  EXPECT_FALSE(std::signbit(r.v));
  EXPECT_EQ(first_derivative<K>(r, s, 0), -1.0);
}

TYPED_TEST(ScalarRules, Hypot) {
  check_binary<TypeParam>([](auto a, auto b) { return hypot(a, b); }, hypot_partials,
                          {{3.0, 4.0}, {-1.0, 0.5}, {0.2, -2.0}});
}

TYPED_TEST(ScalarRules, HypotMixedWithDouble) {
  check_unary<TypeParam>([](auto u) { return hypot(u, 1.5); }, [](double u) { return hypot_partials(u, 1.5).fa; },
                         [](double u) { return hypot_partials(u, 1.5).faa; }, {-2.0, 0.5, 3.0});
  check_unary<TypeParam>([](auto u) { return hypot(1.5, u); }, [](double u) { return hypot_partials(1.5, u).fb; },
                         [](double u) { return hypot_partials(1.5, u).fbb; }, {-2.0, 0.5, 3.0});
}

TYPED_TEST(ScalarRules, PowScalarDouble) {
  check_unary<TypeParam>([](auto u) { return pow(u, 2.5); }, [](double u) { return 2.5 * std::pow(u, 1.5); },
                         [](double u) { return 3.75 * std::sqrt(u); }, {0.3, 1.0, 2.2});
  check_unary<TypeParam>([](auto u) { return pow(u, -0.5); }, [](double u) { return -0.5 / (u * std::sqrt(u)); },
                         [](double u) { return 0.75 / (u * u * std::sqrt(u)); }, {0.3, 2.2});
  // Integer exponents work for negative bases, also given as an int.
  check_unary<TypeParam>([](auto u) { return pow(u, 3.0); }, [](double u) { return 3.0 * u * u; },
                         [](double u) { return 6.0 * u; }, {-1.5, 0.4, 1.2});
  check_unary<TypeParam>([](auto u) { return pow(u, 3); }, [](double u) { return 3.0 * u * u; },
                         [](double u) { return 6.0 * u; }, {-1.5, 1.2});
}

TYPED_TEST(ScalarRules, PowDoubleScalar) {
  for (double b : {1.7, 0.3}) {
    const double l = std::log(b);
    check_unary<TypeParam>([b](auto u) { return pow(b, u); }, [b, l](double u) { return std::pow(b, u) * l; },
                           [b, l](double u) { return std::pow(b, u) * l * l; }, {-1.5, 0.0, 0.3, 0.5, 2.0});
  }
}

// pow(u, 0) and pow(0, u) with u > 0 are constants whatever the seed (cases 1 and 4 of
// derivative_scalar.hpp): every derivative part is +0, not the -0 (or NaN) that 0 times a
// negative (or non-finite) seed part would give, so that the three scalar kinds agree bit for bit.
TYPED_TEST(ScalarRules, PowWithAConstantResultHasZeroDerivativeParts) {
  using K = Kind<TypeParam>;
  const TypeParam a = K::sample_a();  // derivative parts of both signs
  for (const TypeParam& r : {pow(a, 0.0), pow(0.0, a * a), pow(a, TypeParam(0.0))}) {
    const auto parts = K::parts(r);
    EXPECT_EQ(parts[0], r.v);
    for (std::size_t i = 1; i < parts.size(); ++i) {
      EXPECT_EQ(parts[i], 0.0) << i;
      EXPECT_FALSE(std::signbit(parts[i])) << i;
    }
  }
}

TYPED_TEST(ScalarRules, PowScalarScalar) {
  check_binary<TypeParam>(
      [](auto a, auto b) { return pow(a, b); },
      [](double a, double b) {
        const double f = std::pow(a, b), l = std::log(a);
        return Partials{b * f / a, f * l, b * (b - 1) * f / (a * a), f / a * (1 + b * l), f * l * l};
      },
      {{0.7, 1.5}, {2.0, -0.5}, {1.3, 2.0}});
}

}  // namespace
