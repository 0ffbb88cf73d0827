// Tests of STM/STT composition (seed paper Eq. 4 and 5): against the chain rule of explicit maps,
// against the naive O(n^5) formula, associativity, identity, tree == sequential, symmetry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "sens_test/compare.hpp"
#include "sens_test/compose_oracle.hpp"

namespace {

using sens::SensitivityMap;
using sens_test::max_abs;
using sens_test::max_rel_diff;
using sens_test::near_rel_lt;

// Random map with entries of mixed magnitude (sign * 10^U(-2, 2)); psi symmetric in its last two
// indices when `symmetric`.
SensitivityMap random_map(int n, int order, std::mt19937_64& rng, bool symmetric = true) {
  std::uniform_real_distribution<double> ex(-2.0, 2.0), u(-1.0, 1.0);
  auto draw = [&] { return (u(rng) < 0 ? -1.0 : 1.0) * std::pow(10.0, ex(rng)); };
  SensitivityMap m = SensitivityMap::identity(n, order);
  for (double& v : m.phi) v = draw();
  if (order == 2) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = symmetric ? j : 0; k < n; ++k) {
          const double v = draw();
          m.psi[(i * n + j) * n + k] = v;
          if (symmetric) m.psi[(i * n + k) * n + j] = v;
        }
  }
  return m;
}

// A well-conditioned map: phi orthogonal (Gram-Schmidt of a random matrix), psi small and
// symmetric, so that long products neither blow up nor vanish.
SensitivityMap orthogonal_map(int n, int order, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SensitivityMap m = SensitivityMap::identity(n, order);
  std::vector<double> q(static_cast<std::size_t>(n * n));
  for (double& v : q) v = u(rng);
  for (int r = 0; r < n; ++r) {  // rows r of q made orthonormal
    for (int p = 0; p < r; ++p) {
      double d = 0;
      for (int c = 0; c < n; ++c) d += q[r * n + c] * q[p * n + c];
      for (int c = 0; c < n; ++c) q[r * n + c] -= d * q[p * n + c];
    }
    double s = 0;
    for (int c = 0; c < n; ++c) s += q[r * n + c] * q[r * n + c];
    for (int c = 0; c < n; ++c) q[r * n + c] /= std::sqrt(s);
  }
  m.phi = q;
  if (order == 2)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = j; k < n; ++k) m.psi[(i * n + j) * n + k] = m.psi[(i * n + k) * n + j] = 0.01 * u(rng);
  return m;
}

// ---------------------------------------------------------------------------------------------
// A second-order forward-mode number in 3 variables (value, gradient, Hessian), used only to
// differentiate the composite h(g(x)) directly, independently of Eq. 5.
struct Jet2 {
  double v = 0, g[3] = {}, h[3][3] = {};
};
Jet2 variable(double x, int j) {
  Jet2 r;
  r.v = x;
  r.g[j] = 1;
  return r;
}
Jet2 operator+(const Jet2& a, const Jet2& b) {
  Jet2 r;
  r.v = a.v + b.v;
  for (int i = 0; i < 3; ++i) {
    r.g[i] = a.g[i] + b.g[i];
    for (int j = 0; j < 3; ++j) r.h[i][j] = a.h[i][j] + b.h[i][j];
  }
  return r;
}
Jet2 operator*(double s, const Jet2& a) {
  Jet2 r;
  r.v = s * a.v;
  for (int i = 0; i < 3; ++i) {
    r.g[i] = s * a.g[i];
    for (int j = 0; j < 3; ++j) r.h[i][j] = s * a.h[i][j];
  }
  return r;
}
Jet2 operator-(const Jet2& a, const Jet2& b) { return a + (-1.0) * b; }
// (ab)'' = a'' b + a' b'^T + b' a'^T + a b''
Jet2 operator*(const Jet2& a, const Jet2& b) {
  Jet2 r;
  r.v = a.v * b.v;
  for (int i = 0; i < 3; ++i) {
    r.g[i] = a.g[i] * b.v + a.v * b.g[i];
    for (int j = 0; j < 3; ++j) r.h[i][j] = a.h[i][j] * b.v + a.g[i] * b.g[j] + b.g[i] * a.g[j] + a.v * b.h[i][j];
  }
  return r;
}

// Two explicit smooth maps R^3 -> R^3 (polynomials up to degree 3), templated so that they run on
// double and on Jet2.
template <class T>
void map_g(const T* x, T* y) {
  y[0] = x[0] + 0.5 * (x[1] * x[2]) - 0.3 * (x[0] * x[0]);
  y[1] = x[1] - 0.2 * (x[0] * x[2]) + 0.4 * (x[0] * (x[2] * x[2]));
  y[2] = x[2] + 0.1 * (x[0] * (x[1] * x[2])) + 0.7 * (x[1] * x[1]);
}
template <class T>
void map_h(const T* y, T* z) {
  z[0] = y[0] * y[1] + 0.3 * (y[2] * (y[2] * y[2])) - y[0];
  z[1] = y[1] + 0.25 * ((y[0] * y[0]) * y[2]);
  z[2] = 0.6 * y[2] - y[0] * (y[1] * y[2]) + 0.2 * (y[1] * y[1]);
}

// Their Jacobians and Hessians, derived by hand, as order-2 maps at a point. Rows of J are
// components; H is one symmetric 3 x 3 block per component.
// clang-format off
SensitivityMap derivatives_g(const double* x) {
  SensitivityMap m = SensitivityMap::identity(3, 2);
  const double J[9] = {
      1 - 0.6 * x[0],                   0.5 * x[2],                     0.5 * x[1],
      -0.2 * x[2] + 0.4 * x[2] * x[2],  1.0,                            -0.2 * x[0] + 0.8 * x[0] * x[2],
      0.1 * x[1] * x[2],                0.1 * x[0] * x[2] + 1.4 * x[1], 1 + 0.1 * x[0] * x[1]};
  const double H[27] = {
      -0.6, 0, 0,
      0, 0, 0.5,
      0, 0.5, 0,

      0, 0, -0.2 + 0.8 * x[2],
      0, 0, 0,
      -0.2 + 0.8 * x[2], 0, 0.8 * x[0],

      0, 0.1 * x[2], 0.1 * x[1],
      0.1 * x[2], 1.4, 0.1 * x[0],
      0.1 * x[1], 0.1 * x[0], 0};
  m.phi.assign(J, J + 9);
  m.psi.assign(H, H + 27);
  return m;
}
SensitivityMap derivatives_h(const double* y) {
  SensitivityMap m = SensitivityMap::identity(3, 2);
  const double J[9] = {
      y[1] - 1,           y[0],                      0.9 * y[2] * y[2],
      0.5 * y[0] * y[2],  1.0,                       0.25 * y[0] * y[0],
      -y[1] * y[2],       -y[0] * y[2] + 0.4 * y[1], 0.6 - y[0] * y[1]};
  const double H[27] = {
      0, 1, 0,
      1, 0, 0,
      0, 0, 1.8 * y[2],

      0.5 * y[2], 0, 0.5 * y[0],
      0, 0, 0,
      0.5 * y[0], 0, 0,

      0, -y[2], -y[1],
      -y[2], 0.4, -y[0],
      -y[1], -y[0], 0};
  m.phi.assign(J, J + 9);
  m.psi.assign(H, H + 27);
  return m;
}
// clang-format on

// Derivatives of a map f at x by Jet2, as an order-2 map.
template <class F>
SensitivityMap jet_derivatives(F f, const double* x) {
  Jet2 xj[3], zj[3];
  for (int j = 0; j < 3; ++j) xj[j] = variable(x[j], j);
  f(xj, zj);
  SensitivityMap m = SensitivityMap::identity(3, 2);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      m.phi[i * 3 + j] = zj[i].g[j];
      for (int k = 0; k < 3; ++k) m.psi[(i * 3 + j) * 3 + k] = zj[i].h[j][k];
    }
  return m;
}

// ---------------------------------------------------------------------------------------------

TEST(Compose, HandDerivativesOfTestMapsAreRight) {
  const double x[3] = {0.7, -1.3, 0.4};
  const SensitivityMap g = derivatives_g(x), gj = jet_derivatives([](const Jet2*a, Jet2*b) { map_g(a, b); }, x);
  EXPECT_TRUE(near_rel_lt("phi", g.phi, gj.phi, 1e-15));
  EXPECT_TRUE(near_rel_lt("psi", g.psi, gj.psi, 1e-15));
  const SensitivityMap h = derivatives_h(x), hj = jet_derivatives([](const Jet2*a, Jet2*b) { map_h(a, b); }, x);
  EXPECT_TRUE(near_rel_lt("phi", h.phi, hj.phi, 1e-15));
  EXPECT_TRUE(near_rel_lt("psi", h.psi, hj.psi, 1e-15));
}

TEST(Compose, Eq5MatchesDerivativesOfTheComposite) {
  for (const auto& x : std::vector<std::vector<double>>{{0.7, -1.3, 0.4}, {-0.2, 0.5, 1.1}, {1.5, 0.9, -0.8}}) {
    double y[3];
    map_g(x.data(), y);
    const SensitivityMap composed = sens::compose(derivatives_h(y), derivatives_g(x.data()));
    const SensitivityMap direct = jet_derivatives(
        [](const Jet2* a, Jet2* c) {
          Jet2 b[3];
          map_g(a, b);
          map_h(b, c);
        },
        x.data());
    EXPECT_EQ(composed.order, 2);
    EXPECT_TRUE(near_rel_lt("phi", composed.phi, direct.phi, 1e-14));
    EXPECT_TRUE(near_rel_lt("psi", composed.psi, direct.psi, 1e-14));

    // And a sanity check of the composite Hessian by central differences of the composite map.
    const double d = 1e-4;
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        auto eval = [&](double sj, double sk, double* z) {
          double xx[3] = {x[0], x[1], x[2]}, yy[3];
          xx[j] += sj;
          xx[k] += sk;
          map_g(xx, yy);
          map_h(yy, z);
        };
        double zpp[3], zpm[3], zmp[3], zmm[3];
        eval(d, d, zpp);
        eval(d, -d, zpm);
        eval(-d, d, zmp);
        eval(-d, -d, zmm);
        for (int i = 0; i < 3; ++i) {
          const double fd = (zpp[i] - zpm[i] - zmp[i] + zmm[i]) / (4 * d * d);
          EXPECT_NEAR(composed.psi[(i * 3 + j) * 3 + k], fd, 1e-6 * (1 + std::fabs(fd)));
        }
      }
  }
}

TEST(Compose, SttMatchesNaiveEq5) {
  // Direct O(n^5) transcription of Eq. 5, on non-symmetric random data.
  std::mt19937_64 rng(7);
  const int n = 5;
  const SensitivityMap a = random_map(n, 2, rng, false), b = random_map(n, 2, rng, false);
  const SensitivityMap c = sens::compose(b, a);
  std::vector<double> psi(n * n * n, 0.0), terms(n * n * n, 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        double s = 0, abs_s = 0;
        for (int l = 0; l < n; ++l) {
          const double t1 = b.phi[i * n + l] * a.psi[(l * n + j) * n + k];
          s += t1;
          abs_s += std::fabs(t1);
          for (int m = 0; m < n; ++m) {
            const double t2 = b.psi[(i * n + l) * n + m] * a.phi[l * n + j] * a.phi[m * n + k];
            s += t2;
            abs_s += std::fabs(t2);
          }
        }
        psi[(i * n + j) * n + k] = s;
        terms[(i * n + j) * n + k] = abs_s;
      }
  for (std::size_t q = 0; q < psi.size(); ++q) EXPECT_NEAR(c.psi[q], psi[q], 1e-14 * terms[q]) << q;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double s = 0, abs_s = 0;
      for (int l = 0; l < n; ++l) {
        s += b.phi[i * n + l] * a.phi[l * n + j];
        abs_s += std::fabs(b.phi[i * n + l] * a.phi[l * n + j]);
      }
      EXPECT_NEAR(c.phi[i * n + j], s, 1e-15 * abs_s);
    }
}

TEST(Compose, IdentityIsNeutral) {
  std::mt19937_64 rng(1);
  for (int order : {1, 2}) {
    const SensitivityMap m = random_map(6, order, rng);
    const SensitivityMap id = SensitivityMap::identity(6, order);
    for (const SensitivityMap& r : {sens::compose(id, m), sens::compose(m, id)}) {
      ASSERT_EQ(r.phi.size(), m.phi.size());
      ASSERT_EQ(r.psi.size(), m.psi.size());
      for (std::size_t q = 0; q < m.phi.size(); ++q) EXPECT_DOUBLE_EQ(r.phi[q], m.phi[q]);
      for (std::size_t q = 0; q < m.psi.size(); ++q) EXPECT_DOUBLE_EQ(r.psi[q], m.psi[q]);
    }
  }
}

TEST(Compose, IsAssociative) {
  std::mt19937_64 rng(2);
  for (int order : {1, 2})
    for (int trial = 0; trial < 20; ++trial) {
      const SensitivityMap a = random_map(6, order, rng), b = random_map(6, order, rng), c = random_map(6, order, rng);
      const SensitivityMap left = sens::compose(sens::compose(c, b), a);
      const SensitivityMap right = sens::compose(c, sens::compose(b, a));
      EXPECT_TRUE(near_rel_lt("phi", left.phi, right.phi, 1e-14));
      if (order == 2) {
        EXPECT_TRUE(near_rel_lt("psi", left.psi, right.psi, 1e-14));
      }
    }
}

TEST(Compose, PreservesSymmetryOfPsi) {
  std::mt19937_64 rng(3);
  const int n = 6;
  const SensitivityMap c = sens::compose(random_map(n, 2, rng), random_map(n, 2, rng));
  const double s = max_abs(c.psi);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = j + 1; k < n; ++k)
        EXPECT_LE(std::fabs(c.psi[(i * n + j) * n + k] - c.psi[(i * n + k) * n + j]),
                  4e-15 * s);  // worst seen over 200 seeds: 6.5e-16
}

TEST(Compose, TreeEqualsSequential) {
  std::mt19937_64 rng(4);
  for (int order : {1, 2})
    for (int m : {1, 2, 3, 7, 64, 1000}) {
      std::vector<SensitivityMap> maps;
      for (int k = 0; k < m; ++k) maps.push_back(orthogonal_map(6, order, rng));
      const SensitivityMap t = sens::tree_product(maps), s = sens::sequential_product(maps);
      ASSERT_EQ(t.order, order);
      ASSERT_EQ(t.n, 6);
      if (m <= 2) {  // the same single composition (or none): identical
        EXPECT_EQ(t.phi, s.phi);
        EXPECT_EQ(t.psi, s.psi);
      }
      if (m == 1) {
        EXPECT_EQ(t.phi, maps[0].phi);
      }
      // Rounding grows with the number of compositions: about 1e-16 per level for phi.
      EXPECT_TRUE(near_rel_lt("phi", t.phi, s.phi, 1e-13)) << "order " << order << ", m = " << m;
      if (order == 2) {
        EXPECT_TRUE(near_rel_lt("psi", t.psi, s.psi, 1e-13)) << "m = " << m;
      }
    }
}

TEST(Compose, SequentialProductIsTimeOrdered) {
  // maps = {a, b}: the product is b o a, not a o b.
  std::mt19937_64 rng(5);
  const SensitivityMap a = random_map(4, 2, rng), b = random_map(4, 2, rng);
  const SensitivityMap p = sens::sequential_product({a, b}), q = sens::compose(b, a);
  EXPECT_EQ(p.phi, q.phi);
  EXPECT_EQ(p.psi, q.psi);
  EXPECT_GT(max_rel_diff(sens::compose(a, b).phi, q.phi), 1e-3);
}

TEST(Compose, RejectsMismatchedMaps) {
  const SensitivityMap a = SensitivityMap::identity(6, 2), b = SensitivityMap::identity(5, 2);
  try {
    sens::compose(a, b);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "sens::compose: the maps must have the same dimension and order, but the later map is (n = 6, order = 2, "
        "phi.size() = 36, psi.size() = 216) and the earlier map is (n = 5, order = 2, phi.size() = 25, psi.size() "
        "= 125)");
  }
  EXPECT_THROW(sens::compose(a, SensitivityMap::identity(6, 1)), std::invalid_argument);
  SensitivityMap broken = a;
  broken.psi.pop_back();
  EXPECT_THROW(sens::compose(a, broken), std::invalid_argument);
  EXPECT_THROW(sens::tree_product({}), std::invalid_argument);
  EXPECT_THROW(sens::sequential_product({a, b}), std::invalid_argument);
  EXPECT_THROW(SensitivityMap::identity(3, 3), std::invalid_argument);
  EXPECT_THROW(SensitivityMap::identity(0, 1), std::invalid_argument);
}

}  // namespace
