// The tests' own comparison helpers (sens_test/compare.hpp) fail where a careless comparison
// would pass: NaN or infinite entries, a size mismatch, an empty result, nothing to compare; and
// the reference orbit (sens_test/reference_orbit.hpp) is the paper's.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "sens_test/compare.hpp"
#include "sens_test/reference_orbit.hpp"

namespace {

using namespace sens_test;
using Vec = std::vector<double>;

constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();
constexpr double inf_v = std::numeric_limits<double>::infinity();

// The failure message of an AssertionResult that must be a failure.
std::string failure_of(const ::testing::AssertionResult& r) {
  EXPECT_FALSE(r) << "expected a failure, got: " << r.message();
  return r.message();
}

void expect_contains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
}

TEST(CompareMeasures, MaxRelDiffIsMaxAbsDiffOverMaxAbsReference) {
  EXPECT_EQ(max_rel_diff(Vec{1.0, 2.0, 4.0}, Vec{1.0, 2.5, 4.0}), 0.5 / 4.0);
  EXPECT_EQ(max_rel_diff(Vec{-3.0, 0.0}, Vec{-2.0, 0.0}), 0.5);
  EXPECT_EQ(max_rel_diff(Vec{}, Vec{}), 0.0);
  EXPECT_EQ(max_rel_diff(Vec{0.0, 0.0}, Vec{0.0, 0.0}), 0.0);
  EXPECT_EQ(max_rel_diff(Vec{1e-300}, Vec{0.0}), inf_v);  // a reference of zeros
  EXPECT_EQ(max_abs_diff(Vec{1.0, -2.0}, Vec{1.5, -4.0}), 2.0);
  EXPECT_EQ(max_abs(Vec{1.0, -7.0, 3.0}), 7.0);
}

TEST(CompareMeasures, NonFiniteEntriesGiveNaNAndSizeMismatchesInfinity) {
  // std::max(num, NaN) keeps num: the helpers these replace let a NaN through.
  EXPECT_TRUE(std::isnan(max_rel_diff(Vec{1.0, nan_v}, Vec{1.0, 2.0})));
  EXPECT_TRUE(std::isnan(max_rel_diff(Vec{1.0, 2.0}, Vec{nan_v, 2.0})));
  EXPECT_TRUE(std::isnan(max_rel_diff(Vec{inf_v}, Vec{inf_v})));
  EXPECT_TRUE(std::isnan(max_rel_diff(Vec{1.0}, Vec{-inf_v})));
  EXPECT_TRUE(std::isnan(max_abs_diff(Vec{nan_v}, Vec{0.0})));
  EXPECT_TRUE(std::isnan(max_abs(Vec{0.0, nan_v})));
  EXPECT_EQ(max_rel_diff(Vec{}, Vec{1.0, 2.0}), inf_v);
  EXPECT_EQ(max_rel_diff(Vec{1.0, 2.0, 3.0}, Vec{1.0, 2.0}), inf_v);
  EXPECT_EQ(max_abs_diff(Vec{1.0}, Vec{}), inf_v);
  EXPECT_TRUE(std::isnan(nan_max(1.0, nan_v)));
  EXPECT_TRUE(std::isnan(nan_max(nan_v, 1.0)));
  EXPECT_EQ(nan_max(1.0, 2.0), 2.0);
  EXPECT_EQ(nan_max(3.0, 2.0), 3.0);
}

TEST(CompareAssertions, NearRelPassesWithinTheTolerance) {
  EXPECT_TRUE(near_rel("v", Vec{1.0, 2.0}, Vec{1.0, 2.0}, 0.0));
  EXPECT_TRUE(near_rel("v", Vec{1.0, 2.0 + 1e-12}, Vec{1.0, 2.0}, 1e-12));
  EXPECT_TRUE(near_rel("v", Vec{0.5}, Vec{1.0}, 0.5));  // at the tolerance
  EXPECT_TRUE(near_rel_lt("v", Vec{0.5}, Vec{1.0}, 0.5000001));
  EXPECT_FALSE(near_rel_lt("v", Vec{0.5}, Vec{1.0}, 0.5));  // not below the bound
}

TEST(CompareAssertions, NearRelFailsOnNaNOrInfinityAndSaysWhere) {
  expect_contains(failure_of(near_rel("stm", Vec{1.0, nan_v, 3.0}, Vec{1.0, 2.0, 3.0}, 1.0)),
                  "stm: entry 1 of the first is nan (not finite)");
  expect_contains(failure_of(near_rel("stm", Vec{1.0, 2.0}, Vec{inf_v, 2.0}, 1.0)),
                  "stm: entry 0 of the second (reference) is inf (not finite)");
  expect_contains(failure_of(near_rel_lt("stt", Vec{-inf_v}, Vec{-inf_v}, 1.0)), "entry 0 of the first is -inf");
}

TEST(CompareAssertions, NearRelFailsOnASizeMismatchOrNothingToCompare) {
  expect_contains(failure_of(near_rel("stt", Vec{}, Vec(216, 1.0), 1.0)),
                  "stt: sizes differ, 0 vs 216 (one of them is empty); nothing was compared");
  expect_contains(failure_of(near_rel("stm", Vec(36, 1.0), Vec(35, 1.0), 1.0)), "stm: sizes differ, 36 vs 35;");
  expect_contains(failure_of(near_rel("dxf_du", Vec{}, Vec{}, 1.0)), "dxf_du: both are empty; nothing was compared");
}

TEST(CompareAssertions, NearRelFailsAboveTheToleranceAndPrintsTheMeasuredValue) {
  const std::string m = failure_of(near_rel("xf", Vec{1.0, 2.0, 3.003}, Vec{1.0, 2.0, 3.0}, 1e-4));
  expect_contains(m, "xf: max |a - b| / max |b| = 1.000e-03 > tolerance 0.0001");
  expect_contains(m, "largest difference at entry 2 of 3: 3.0030000000000001 vs 3");
  expect_contains(failure_of(near_rel_lt("xf", Vec{2.0}, Vec{1.0}, 1.0)), "= 1.000e+00 >= bound 1");
  expect_contains(failure_of(near_rel("zero", Vec{1e-300}, Vec{0.0}, 1e300)), "= inf > tolerance");
}

TEST(CompareAssertions, SizedAndFinite) {
  EXPECT_TRUE(sized_and_finite("v", Vec{1.0, 2.0}, 2));
  expect_contains(failure_of(sized_and_finite("v", Vec{1.0}, 2)), "v: 1 entries, but 2 were expected");
  expect_contains(failure_of(sized_and_finite("v", Vec{1.0, nan_v}, 2)), "v: entry 1 is nan (not finite)");
}

TEST(CompareAssertions, NearAbsFailsOnNaN) {
  EXPECT_PRED_FORMAT3(near_abs, 1.0, 1.0 + 1e-15, 1e-14);
  EXPECT_FALSE(near_abs("a", "e", "tol", nan_v, 1.0, 1.0));
  EXPECT_FALSE(near_abs("a", "e", "tol", 1.0, nan_v, inf_v));
  expect_contains(failure_of(near_abs("a", "e", "tol", 1.5, 1.0, 0.25)), "a = 1.5 differs from e = 1 by 0.5 > 0.25");
}

TEST(ReferenceOrbit, IsThePapersTableOneOrbit) {
  const sens::OrbitalElements el = seed_elements();
  EXPECT_EQ(el.a, 8300.0);
  EXPECT_EQ(el.e, 0.49);
  EXPECT_DOUBLE_EQ(el.i, 35.0 * std::numbers::pi / 180.0);
  EXPECT_DOUBLE_EQ(el.raan, 20.0 * std::numbers::pi / 180.0);
  EXPECT_DOUBLE_EQ(el.argp, 9.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(el.nu, 0.0);
  EXPECT_EQ(kMu, 398600.4418);
  // At periapsis: |r| = a (1 - e); the period 2 pi sqrt(a^3 / mu) is about 7525 s.
  const std::vector<double> x = seed_state();
  ASSERT_EQ(x.size(), 6u);
  EXPECT_NEAR(std::hypot(x[0], x[1], x[2]), 8300.0 * (1.0 - 0.49), 1e-9);
  EXPECT_NEAR(seed_period(), 7525.37, 0.01);
  const std::array<double, 6> y = seed_state_array();
  EXPECT_EQ(std::vector<double>(y.begin(), y.end()), x);
}

}  // namespace
