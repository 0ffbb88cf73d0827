// sens ocp: flipped Legendre-Gauss-Radau (LGR) nodes, quadrature weights and the
// discretisation matrix D~ of the Flipped Radau Pseudospectral Method (dual-number paper,
// D'Onofrio, Sagliano, Arslantas, Sec. II and IV.A).
//
// The n collocation points tau_1 < ... < tau_n = 1 are the roots of P_{n-1}(tau) - P_n(tau)
// (P_k the Legendre polynomials): the classical LGR points mirrored, so that the final point is
// included and the initial one is not. The discretisation adds tau_0 = -1, so the state is
// represented on n + 1 points by a polynomial of degree n (paper Eq. 8, 10).
//
//  * Weights: the n-point flipped Radau rule integrates every polynomial of degree <= 2n - 2
//    exactly:  w_n = 2 / n^2,  w_i = (1 + tau_i) / (n P_{n-1}(tau_i))^2  (i < n).
//  * D~ (n x (n + 1), paper Eq. 12, 39-40): D~_ij = L_j'(tau_i), i = 1..n, j = 0..n, the
//    derivative of the j-th Lagrange basis polynomial on all n + 1 points evaluated at the
//    collocation point i. It differentiates polynomials of degree <= n exactly. It is built in
//    barycentric form, D~_ij = (b_j / b_i) / (tau_i - tau_j) for j != i, with the diagonal from
//    the rows summing to zero (a constant has derivative 0), which keeps it accurate to rounding
//    for several hundred nodes.
//
// The roots come from Newton's method on P_{n-1} - P_n with the known root tau = 1 deflated,
// started from the Chebyshev-Gauss-Radau points cos(2 pi k / (2n - 1)); each is polished to
// rounding. Legendre values come from the three-term recurrence, which is stable on [-1, 1].
#pragma once

#include <sens/config.hpp>
#include <span>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace ocp {

struct FlippedRadau {
  int n = 0;                    // collocation points
  std::vector<double> tau;      // n + 1 points: tau[0] = -1, tau[1..n] the collocation points, tau[n] = 1
  std::vector<double> weights;  // n quadrature weights, weights[i - 1] belongs to tau[i]
  std::vector<double> d;        // D~, row-major n x (n + 1): d[(i - 1) * (n + 1) + j] = L_j'(tau_i)

  [[nodiscard]] double D(int i, int j) const { return d[static_cast<std::size_t>(i - 1) * (n + 1) + j]; }
};

// The flipped LGR scheme with n >= 1 collocation points. Throws Error(invalid_input) for n < 1.
[[nodiscard]] FlippedRadau flipped_radau(int n);

// Legendre polynomial P_k(x) and its derivative, by the three-term recurrence.
struct LegendreValue {
  double p, dp;
};
[[nodiscard]] LegendreValue legendre(int k, double x);

// Barycentric Lagrange interpolation through arbitrary distinct points (second, "true" form of
// the barycentric formula; Berrut & Trefethen, SIAM Review 46, 2004). Exact at the points and
// numerically stable for point sets that cluster at the ends like the Radau points.
class BarycentricInterpolant {
 public:
  BarycentricInterpolant() = default;
  explicit BarycentricInterpolant(std::vector<double> points);

  [[nodiscard]] const std::vector<double>& points() const { return m_points; }
  [[nodiscard]] const std::vector<double>& weights() const { return m_weights; }

  // The interpolant of the values v[k * stride + c] (k over the points) at x, for c = 0..dim-1,
  // written to out[0..dim). Values at a point are returned exactly.
  void evaluate(double x, std::span<const double> values, int dim, int stride, double* out) const;

 private:
  std::vector<double> m_points;
  std::vector<double> m_weights;
};

}  // namespace ocp
SENS_END_NAMESPACE
