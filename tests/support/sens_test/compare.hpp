// The comparisons of the tests, in one place, written so that they cannot pass by accident: a
// NaN or an infinity anywhere, a size mismatch (an empty result included) or nothing to compare
// makes them fail, with a message that says which and prints the measured value.
//
//   max_rel_diff(a, b)   max_i |a_i - b_i| / max_i |b_i| (the measure of `sens validate`)
//   max_abs_diff(a, b)   max_i |a_i - b_i|
//   max_abs(a)           max_i |a_i|
//   nan_max(a, b)        the larger of two measured errors, NaN if either is NaN
//
// The measures return NaN if any entry is NaN or infinite, +inf on a size mismatch, 0 for two
// empty vectors; max_rel_diff is +inf when b is all zero and a is not. For a bound, prefer the
// assertions, which fail on each of those cases with its own message:
//
//   EXPECT_TRUE(near_rel("stm", r.stm, ref.stm, 1e-13));    // max_rel_diff <= tol
//   EXPECT_TRUE(near_rel_lt("stm", r.stm, ref.stm, 1e-13)); // max_rel_diff <  bound
//   EXPECT_PRED_FORMAT3(near_abs, a, e, tol);                // |a - e| <= tol, for scalars
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <utility>

namespace sens_test {

namespace detail {

// printf-formatted number (gtest's own streams print 17 digits: 1e-13 would read 9.9999999999999998e-14).
inline std::string num(double x, const char* spec = "%.3e") {
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, x);
  return buf;
}

inline bool all_finite(std::span<const double> v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// The first entry that is NaN or infinite, or v.size() if there is none.
inline std::size_t first_non_finite(std::span<const double> v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) return i;
  return v.size();
}

}  // namespace detail

inline double max_abs(std::span<const double> a) {
  if (!detail::all_finite(a)) return std::numeric_limits<double>::quiet_NaN();
  double m = 0.0;
  for (double x : a) m = std::fmax(m, std::fabs(x));
  return m;
}

inline double max_abs_diff(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  if (!detail::all_finite(a) || !detail::all_finite(b)) return std::numeric_limits<double>::quiet_NaN();
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::fmax(m, std::fabs(a[i] - b[i]));
  return m;
}

inline double max_rel_diff(std::span<const double> a, std::span<const double> b) {
  const double num = max_abs_diff(a, b);
  if (!std::isfinite(num)) return num;
  const double den = max_abs(b);
  if (den == 0.0) return num == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return num / den;
}

// For running worst cases: std::max(worst, NaN) would keep `worst` and hide the NaN.
inline double nan_max(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::numeric_limits<double>::quiet_NaN();
  return a < b ? b : a;
}

namespace detail {

enum class Bound { at_most, below };

inline ::testing::AssertionResult check_rel(const char* what, std::span<const double> a, std::span<const double> b,
                                            double tol, Bound bound) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << what << ": sizes differ, " << a.size() << " vs " << b.size()
                                         << (a.empty() || b.empty() ? " (one of them is empty)" : "")
                                         << "; nothing was compared";
  if (a.empty()) return ::testing::AssertionFailure() << what << ": both are empty; nothing was compared";
  for (const auto& [v, side] : {std::pair{a, "first"}, std::pair{b, "second (reference)"}}) {
    const std::size_t i = first_non_finite(v);
    if (i < v.size())
      return ::testing::AssertionFailure()
             << what << ": entry " << i << " of the " << side << " is " << num(v[i], "%g") << " (not finite)";
  }
  std::size_t worst = 0;
  for (std::size_t i = 1; i < a.size(); ++i)
    if (std::fabs(a[i] - b[i]) > std::fabs(a[worst] - b[worst])) worst = i;
  const double d = max_rel_diff(a, b);
  const bool ok = bound == Bound::at_most ? d <= tol : d < tol;
  if (ok) return ::testing::AssertionSuccess() << what << ": max |a - b| / max |b| = " << num(d);
  return ::testing::AssertionFailure() << what << ": max |a - b| / max |b| = " << num(d)
                                       << (bound == Bound::at_most ? " > tolerance " : " >= bound ") << num(tol, "%g")
                                       << " (largest difference at entry " << worst << " of " << a.size() << ": "
                                       << num(a[worst], "%.17g") << " vs " << num(b[worst], "%.17g")
                                       << "; max |b| = " << num(max_abs(b), "%.6g") << ")";
}

}  // namespace detail

// max_rel_diff(a, b) <= tol, b being the reference.
inline ::testing::AssertionResult near_rel(const char* what, std::span<const double> a, std::span<const double> b,
                                           double tol) {
  return detail::check_rel(what, a, b, tol, detail::Bound::at_most);
}

// max_rel_diff(a, b) < bound (for the assertions written as EXPECT_LT).
inline ::testing::AssertionResult near_rel_lt(const char* what, std::span<const double> a, std::span<const double> b,
                                              double bound) {
  return detail::check_rel(what, a, b, bound, detail::Bound::below);
}

// v has n entries, all finite (for results that are only used through a derived quantity).
inline ::testing::AssertionResult sized_and_finite(const char* what, std::span<const double> v, std::size_t n) {
  if (v.size() != n)
    return ::testing::AssertionFailure() << what << ": " << v.size() << " entries, but " << n << " were expected";
  const std::size_t i = detail::first_non_finite(v);
  if (i < v.size())
    return ::testing::AssertionFailure() << what << ": entry " << i << " is " << detail::num(v[i], "%g")
                                         << " (not finite)";
  return ::testing::AssertionSuccess();
}

// |a - e| <= tol for scalars, as a predicate-formatter: EXPECT_PRED_FORMAT3(near_abs, a, e, tol).
// Fails on NaN (a NaN difference is never within any tolerance).
inline ::testing::AssertionResult near_abs(const char* a_expr, const char* e_expr, const char* /*tol_expr*/, double a,
                                           double e, double tol) {
  if (std::fabs(a - e) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a_expr << " = " << a << " differs from " << e_expr << " = " << e << " by "
                                       << std::fabs(a - e) << " > " << tol;
}

}  // namespace sens_test
