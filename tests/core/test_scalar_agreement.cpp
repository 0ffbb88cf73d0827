// The first-order parts of HyperDual (gradient) and HyperPair (e1, e2) are computed with exactly
// the floating-point operations of Dual, so that `dual`, `hyperdual` and `variational` give
// bit-identical STMs (every exact backend differentiates the same discrete map the same way).
#include <gtest/gtest.h>

#include <random>
#include <sens/scalar/scalar_traits.hpp>

namespace {

using namespace sens;

// Counts, over random points and random derivative parts, the evaluations of f whose first-order
// parts differ in any bit between Dual<3>, HyperDual<3> and HyperPair.
template <class F>
void expect_first_order_bit_identical(const char* name, F f, double lo = 0.1, double hi = 0.9) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> value(lo, hi), slope(-2.0, 2.0);
  int bad_hyper_dual = 0, bad_hyper_pair = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Dual<3> a[3];
    HyperDual<3> A[3];
    HyperPair P[3];
    for (int i = 0; i < 3; ++i) {
      a[i].v = A[i].v = P[i].v = value(rng);
      for (int j = 0; j < 3; ++j) a[i].d[j] = A[i].g[j] = slope(rng);
      for (double& h : A[i].h) h = slope(rng);  // second-order parts must not leak into the gradient
      P[i].e1 = a[i].d[0];
      P[i].e2 = a[i].d[1];
      P[i].e12 = slope(rng);
    }
    const auto x = f(a[0], a[1], a[2]);
    const auto X = f(A[0], A[1], A[2]);
    const auto Y = f(P[0], P[1], P[2]);
    bool same = x.v == X.v;
    for (int j = 0; j < 3; ++j) same = same && x.d[j] == X.g[j];
    bad_hyper_dual += !same;
    bad_hyper_pair += !(x.v == Y.v && x.d[0] == Y.e1 && x.d[1] == Y.e2);
  }
  EXPECT_EQ(bad_hyper_dual, 0) << name << ": HyperDual gradient differs from Dual";
  EXPECT_EQ(bad_hyper_pair, 0) << name << ": HyperPair e1/e2 differ from Dual";
}

// Every operation and elementary function, each called as op(name, f) with f a generic lambda of
// three arguments (arguments in (0.1, 0.9)).
template <class Op>
void for_each_operation(Op op) {
  op("add", [](auto a, auto b, auto) { return a + b; });
  op("mul", [](auto a, auto b, auto) { return a * b; });
  op("div", [](auto a, auto b, auto) { return a / b; });
  op("ddiv", [](auto, auto b, auto) { return 2.5 / b; });
  op("divd", [](auto a, auto, auto) { return a / 2.5; });
  op("muld", [](auto a, auto, auto) { return 2.5 * a; });
  op("sqrt", [](auto, auto b, auto) { return sqrt(b); });
  op("cbrt", [](auto, auto b, auto) { return cbrt(b); });
  op("exp", [](auto a, auto, auto) { return exp(a); });
  op("log", [](auto, auto b, auto) { return log(b); });
  op("sin", [](auto a, auto, auto) { return sin(a); });
  op("cos", [](auto a, auto, auto) { return cos(a); });
  op("tan", [](auto a, auto, auto) { return tan(a); });
  op("asin", [](auto a, auto, auto) { return asin(a); });
  op("acos", [](auto a, auto, auto) { return acos(a); });
  op("atan", [](auto a, auto, auto) { return atan(a); });
  op("atan2", [](auto a, auto b, auto) { return atan2(a, b); });
  op("atan2d", [](auto a, auto, auto) { return atan2(a, 0.7); });
  op("datan2", [](auto a, auto, auto) { return atan2(0.7, a); });
  op("sinh", [](auto a, auto, auto) { return sinh(a); });
  op("cosh", [](auto a, auto, auto) { return cosh(a); });
  op("tanh", [](auto a, auto, auto) { return tanh(a); });
  op("abs", [](auto, auto, auto c) { return abs(c); });
  op("hypot", [](auto a, auto b, auto) { return hypot(a, b); });
  op("hypotd", [](auto a, auto, auto) { return hypot(a, 0.3); });
  op("dhypot", [](auto a, auto, auto) { return hypot(0.3, a); });
  op("powd", [](auto, auto b, auto) { return pow(b, 3.07); });
  op("powi", [](auto, auto b, auto) { return pow(b, 3.0); });
  op("pow2", [](auto, auto b, auto) { return pow(b, 2.0); });
  op("powh", [](auto, auto b, auto) { return pow(b, 0.5); });
  op("pow", [](auto a, auto b, auto) { return pow(b, a); });
  op("dpow", [](auto a, auto, auto) { return pow(2.0, a); });
  op("sub", [](auto a, auto b, auto) { return a - b; });
  op("dsub", [](auto a, auto, auto) { return 1.5 - a; });
  op("neg", [](auto a, auto, auto) { return -a; });
}

TEST(ScalarAgreement, FirstOrderPartsAreBitIdenticalAcrossScalarTypes) {
  for_each_operation([](const char* name, auto f) { expect_first_order_bit_identical(name, f); });
}

// The eps1 eps2 part of HyperPair is the (0, 1) entry of HyperDual<2>'s Hessian computed with the
// same operations, so `hyperdual mode=pairs` and `mode=vector` give bit-identical STTs.
template <class F>
void expect_second_order_bit_identical(const char* name, F f, double lo = 0.1, double hi = 0.9) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> value(lo, hi), slope(-2.0, 2.0);
  int bad = 0;
  for (int trial = 0; trial < 200; ++trial) {
    HyperDual<2> A[3];
    HyperPair P[3];
    for (int i = 0; i < 3; ++i) {
      A[i].v = P[i].v = value(rng);
      A[i].g[0] = P[i].e1 = slope(rng);
      A[i].g[1] = P[i].e2 = slope(rng);
      A[i].h[0] = slope(rng);
      A[i].h[2] = slope(rng);
      A[i].h[1] = P[i].e12 = slope(rng);
    }
    const auto X = f(A[0], A[1], A[2]);
    const auto Y = f(P[0], P[1], P[2]);
    bad += !(X.v == Y.v && X.g[0] == Y.e1 && X.g[1] == Y.e2 && X.h[1] == Y.e12);
  }
  EXPECT_EQ(bad, 0) << name << ": HyperPair differs from HyperDual<2>";
}

TEST(ScalarAgreement, HyperPairIsBitIdenticalToHyperDualPairEntry) {
  for_each_operation([](const char* name, auto f) { expect_second_order_bit_identical(name, f); });
}

}  // namespace
