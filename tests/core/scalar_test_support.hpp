// What the scalar tests (test_scalar_rules.cpp and the type-specific test_dual.cpp,
// test_hyper_dual.cpp, test_hyper_pair.cpp) share: the tolerances, the comparison macros, a
// 5-point central difference, and the long chain of operations of the ValueBitIdentical tests.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "sens_test/compare.hpp"

namespace sens_test::scalar {

constexpr double kExact = 1e-14;  // analytic rule, relative to the size of the terms
constexpr double kFd = 1e-8;      // 5-point central difference, relative to max(1, |expected|)

using Vec3 = std::array<double, 3>;

// 5-point central difference of f(x, y, z) in coordinate j:
// (-f(+2h) + 8 f(+h) - 8 f(-h) + f(-2h)) / 12h, h = 1e-3 max(1, |p_j|).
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

// Every operation and elementary function in one expression: its value part must be the double
// computation's, bit for bit, for every scalar type.
inline constexpr auto value_chain = [](auto x, auto y, auto z) {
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

}  // namespace sens_test::scalar

// |a - e| <= rel |e| (rel itself when e == 0), and |a - e| <= kFd max(1, |e|).
#define EXPECT_REL(a, e, rel) \
  EXPECT_PRED_FORMAT3(::sens_test::near_abs, a, e, (rel)*std::abs(e) + ((e) == 0.0 ? (rel) : 0.0))
#define EXPECT_FD(a, e) \
  EXPECT_PRED_FORMAT3(::sens_test::near_abs, a, e, ::sens_test::scalar::kFd* std::max(1.0, std::abs(e)))
