// sens: comparing results (the metric of `sens validate`).
#pragma once

#include <sens/config.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE

// max_i |a_i - b_i| / max_i |b_i|: 0 when both are empty; +inf when the sizes differ or b is all
// zero and a is not; NaN when any difference is NaN.
[[nodiscard]] double max_relative_difference(const std::vector<double>& a, const std::vector<double>& b);

SENS_END_NAMESPACE
