#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sens/error.hpp>
#include <sens/ocp/lgr.hpp>
#include <string>

SENS_BEGIN_NAMESPACE
namespace ocp {

namespace {

// The Legendre recurrence in any floating type:
// (j + 1) P_{j+1} = (2j + 1) x P_j - j P_{j-1};   P'_{j+1} = P'_{j-1} + (2j + 1) P_j.
template <class T>
void legendre_t(int k, T x, T& p, T& dp) {
  if (k == 0) {
    p = 1;
    dp = 0;
    return;
  }
  T p0 = 1, p1 = x, d0 = 0, d1 = 1;
  for (int j = 1; j < k; ++j) {
    const T p2 = ((2 * j + 1) * x * p1 - j * p0) / (j + 1);
    const T d2 = d0 + (2 * j + 1) * p1;
    p0 = p1;
    p1 = p2;
    d0 = d1;
    d1 = d2;
  }
  p = p1;
  dp = d1;
}

// Barycentric weights b_j = 1 / prod_{k != j} (x_j - x_k), each factor scaled by 4 / (b - a)
// (the capacity of the interval), which keeps the products near 1 for hundreds of points. The
// common scale cancels in every use (interpolation and differentiation take ratios).
template <class T>
std::vector<T> barycentric_weights(const std::vector<T>& x) {
  const std::size_t m = x.size();
  std::vector<T> b(m, T(1));
  if (m < 2) return b;
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const T c = T(4) / (*hi - *lo);
  for (std::size_t j = 0; j < m; ++j) {
    T prod = 1;
    for (std::size_t k = 0; k < m; ++k)
      if (k != j) prod *= c * (x[j] - x[k]);
    b[j] = T(1) / prod;
  }
  return b;
}

}  // namespace

LegendreValue legendre(int k, double x) {
  LegendreValue v{};
  legendre_t(k, x, v.p, v.dp);
  return v;
}

// Everything is computed in long double (64-bit significand on x86-64) and rounded once: the
// weights and the entries of D~ near tau = -1 are sensitive to the last bits of the nodes (a
// weight there changes by ~1e-9 relative when its node moves by one double ulp, at n = 300).
FlippedRadau flipped_radau(int n) {
  using L = long double;
  if (n < 1) {
    throw Error(ErrorKind::invalid_input,
                "flipped_radau: the number of collocation points must be >= 1, but a value of " + std::to_string(n) +
                    " was given");
  }
  std::vector<L> tau(n + 1, 0.0L);
  tau[0] = -1.0L;
  tau[n] = 1.0L;
  // Interior roots of p = P_{n-1} - P_n, Newton on q = p / (1 - tau) (root 1 deflated):
  // q'/q = p'/p + 1/(1 - tau).
  const L eps = std::numeric_limits<L>::epsilon();
  for (int k = 1; k < n; ++k) {
    L x = std::cos(2.0L * std::numbers::pi_v<L> * k / (2.0L * n - 1.0L));
    for (int it = 0; it < 100; ++it) {
      L a, da, b, db;
      legendre_t(n - 1, x, a, da);
      legendre_t(n, x, b, db);
      const L p = a - b, dp = da - db;
      const L step = p / (dp + p / (1.0L - x));
      x -= step;
      if (std::fabs(step) <= 4 * eps) break;
    }
    tau[n - k] = x;  // k = 1 is the largest interior root
  }
  for (int i = 1; i <= n; ++i) {
    if (!(tau[i] > tau[i - 1])) {
      throw Error(ErrorKind::invalid_input,
                  "flipped_radau: the root finder did not separate the nodes for n = " + std::to_string(n));
    }
  }
  FlippedRadau s;
  s.n = n;
  s.tau.assign(tau.begin(), tau.end());
  s.weights.assign(n, 0.0);
  const L n2 = static_cast<L>(n) * n;
  for (int i = 1; i < n; ++i) {
    L pm1, dpm1;
    legendre_t(n - 1, tau[i], pm1, dpm1);
    s.weights[i - 1] = static_cast<double>((1.0L + tau[i]) / (n2 * pm1 * pm1));
  }
  s.weights[n - 1] = static_cast<double>(2.0L / n2);

  // D~ must differentiate exactly the polynomials sampled at the nodes as stored (doubles): it is
  // built from the rounded nodes, in long double. (Built from the unrounded nodes it would be off
  // by ~1e-11 relative near tau = 1, where its entries are most sensitive to the node positions.)
  const std::vector<L> tr(s.tau.begin(), s.tau.end());
  const std::vector<L> b = barycentric_weights(tr);
  const int cols = n + 1;
  s.d.assign(static_cast<std::size_t>(n) * cols, 0.0);
  std::vector<L> row(cols);
  for (int i = 1; i <= n; ++i) {
    L diag = 0;
    for (int j = 0; j <= n; ++j) {
      if (j == i) continue;
      row[j] = (b[j] / b[i]) / (tr[i] - tr[j]);
      diag -= row[j];
    }
    row[i] = diag;
    for (int j = 0; j <= n; ++j) s.d[static_cast<std::size_t>(i - 1) * cols + j] = static_cast<double>(row[j]);
  }
  return s;
}

BarycentricInterpolant::BarycentricInterpolant(std::vector<double> points)
    : m_points(std::move(points)), m_weights(barycentric_weights(m_points)) {}

void BarycentricInterpolant::evaluate(double x, std::span<const double> values, int dim, int stride,
                                      double* out) const {
  const std::size_t m = m_points.size();
  for (std::size_t k = 0; k < m; ++k) {
    if (x == m_points[k]) {
      for (int c = 0; c < dim; ++c) out[c] = values[k * stride + c];
      return;
    }
  }
  double den = 0.0;
  for (int c = 0; c < dim; ++c) out[c] = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    const double a = m_weights[k] / (x - m_points[k]);
    den += a;
    for (int c = 0; c < dim; ++c) out[c] += a * values[k * stride + c];
  }
  for (int c = 0; c < dim; ++c) out[c] /= den;
}

}  // namespace ocp
SENS_END_NAMESPACE
