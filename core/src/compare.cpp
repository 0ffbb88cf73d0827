#include <algorithm>
#include <cmath>
#include <limits>
#include <sens/compare.hpp>

SENS_BEGIN_NAMESPACE

double max_relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  if (a.empty()) return 0.0;
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = std::abs(a[i] - b[i]);
    if (!(d <= num)) num = d;  // NaN propagates
    den = std::max(den, std::abs(b[i]));
  }
  if (std::isnan(num)) return num;
  if (den == 0.0) return num == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return num / den;
}

SENS_END_NAMESPACE
