// sens: central-difference stencils (the dual-number paper's CD3, CD5 and CD7), the one table the
// finite-difference backend and the optimal-control Jacobian share.
//
// With z_s = z + s h (s = -r..r) and the coefficients below,
//   f'(z)  ~= sum_s first[s + r]  f(z_s) / (first_div h),     error O(h^(2r))
//   f''(z) ~= sum_s second[s + r] f(z_s) / (second_div h^2),  error O(h^(2r))
// (Fornberg, "Generation of finite difference formulas on arbitrarily spaced grids", Math. Comp.
// 51, 1988: the central weights of accuracy order 2r).
#pragma once

#include <cmath>
#include <limits>
#include <sens/config.hpp>
#include <sens/error.hpp>
#include <string>

SENS_BEGIN_NAMESPACE
namespace diff {

struct CentralStencil {
  int points;  // 3, 5 or 7
  int radius;  // r = (points - 1) / 2
  double first[7];
  double first_div;
  double second[7];
  double second_div;
  // Accuracy order 2r of both formulas.
  [[nodiscard]] constexpr int accuracy() const { return 2 * radius; }
};

inline constexpr CentralStencil cd3 = {3, 1, {-1, 0, 1}, 2, {1, -2, 1}, 1};
inline constexpr CentralStencil cd5 = {5, 2, {1, -8, 0, 8, -1}, 12, {-1, 16, -30, 16, -1}, 12};
inline constexpr CentralStencil cd7 = {7, 3, {-1, 9, -45, 0, 45, -9, 1}, 60, {2, -27, 270, -490, 270, -27, 2}, 180};

// CD3, CD5 or CD7 by its number of points; Error(invalid_input) for any other number.
inline const CentralStencil& central_stencil(int points) {
  switch (points) {
    case 3:
      return cd3;
    case 5:
      return cd5;
    case 7:
      return cd7;
    default:
      throw Error(ErrorKind::invalid_input, "a central-difference stencil has 3, 5 or 7 points, but " +
                                                std::to_string(points) + " were asked for");
  }
}

// The default relative step of a stencil of accuracy order p for derivative order d (1 or 2):
// eps^(1/(p + d)), which balances the truncation error ~h^p against the rounding error
// ~eps / h^d when the derivatives of f of successive orders are of similar size.
inline double default_relative_step(const CentralStencil& s, int derivative_order) {
  return std::pow(std::numeric_limits<double>::epsilon(), 1.0 / (s.accuracy() + derivative_order));
}

// A step near h_rel * scale that is exactly representable as a difference: (z + h) - z == h, so
// that the stencil's offsets are exact in floating point.
inline double representable_step(double z, double h) { return (z + h) - z; }

}  // namespace diff
SENS_END_NAMESPACE
