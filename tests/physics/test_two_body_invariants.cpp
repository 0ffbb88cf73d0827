// Physics invariants of the two-body sensitivities from `variational` on the seed orbit: the flow
// of a Hamiltonian system is volume-preserving (det Phi = 1) and symplectic (Phi^T J Phi = J),
// the energy is an integral, the STT is symmetric in its last two indices, and the STM and STT
// predict a perturbed re-propagation to second order (seed Eq. 1):
//   x(x0 + d) - x(x0) = Phi d + 1/2 Psi[d, d] + O(|d|^3).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "physics_support.hpp"

namespace {

using namespace sens_test;
using Mat6 = Eigen::Matrix<double, 6, 6>;
constexpr double eps = std::numeric_limits<double>::epsilon();

Mat6 to_mat6(const Vec& stm) {
  Mat6 m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m(i, j) = stm[i * 6 + j];
  return m;
}

// The STM in the orbit's own units (length a = 8300 km, time 1/n): D Phi D^-1 with
// D = diag(1/L, 1/L, 1/L, T/L, T/L, T/L). A similarity, so the determinant is unchanged, and
// D J D = (T/L^2) J, so it is symplectic iff Phi is; but its entries are all O(1) at t = 0, so
// "to rounding relative to |Phi|^2" means the same for every block.
Mat6 dimensionless(const Mat6& phi) {
  const double len = seed_orbit.a, time = seed_period() / (2 * pi);
  Eigen::Matrix<double, 6, 1> d;
  d << 1 / len, 1 / len, 1 / len, time / len, time / len, time / len;
  return d.asDiagonal() * phi * d.cwiseInverse().asDiagonal();
}

// The canonical symplectic form J = [[0, I], [-I, 0]] on R^6.
Mat6 symplectic_j() {
  Mat6 j = Mat6::Zero();
  j.block<3, 3>(0, 3).setIdentity();
  j.block<3, 3>(3, 0) = -Eigen::Matrix3d::Identity();
  return j;
}

double energy(const Vec& x) {
  const double r = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  return 0.5 * (x[3] * x[3] + x[4] * x[4] + x[5] * x[5]) - kMu / r;
}

class SeedOrbitInvariants : public ::testing::TestWithParam<int> {};

// det Phi = 1 (Liouville). Both invariants are checked on the dimensionless STM, relative to
// |Phi|^2, the size of the products the determinant and Phi^T J Phi are made of: the integrator's
// error, which is mostly along the secular (rank-one) direction, leaves them intact to a few
// eps. Measured on this machine (dimensionless max|Phi| = 218, 2180, 21800):
//   revs   |det - 1|   / |Phi|^2    |Phi^T J Phi - J|   / |Phi|^2
//      1   7.5e-13     1.6e-17      4.6e-12             9.6e-17
//     10   1.3e-10     2.8e-17      6.0e-10             1.3e-16
//    100   2.5e-08     5.3e-17      1.5e-07             3.2e-16
TEST_P(SeedOrbitInvariants, DeterminantIsOne) {
  const sens::Result& r = seed_run(GetParam());
  const Mat6 phi = dimensionless(to_mat6(r.stm));
  const double det = phi.determinant(), scale = phi.cwiseAbs().maxCoeff() * phi.cwiseAbs().maxCoeff();
  std::printf("[invariants] %3d revs: |det(Phi) - 1| = %.2e, / max|Phi|^2 = %.2e (dimensionless max|Phi| = %.3g)\n",
              GetParam(), std::abs(det - 1.0), std::abs(det - 1.0) / scale, std::sqrt(scale));
  EXPECT_LT(std::abs(det - 1.0) / scale, 10 * eps);
}

// Phi^T J Phi = J, to rounding relative to |Phi|^2.
TEST_P(SeedOrbitInvariants, StmIsSymplectic) {
  const sens::Result& r = seed_run(GetParam());
  const Mat6 phi = dimensionless(to_mat6(r.stm)), j = symplectic_j();
  const double defect = (phi.transpose() * j * phi - j).cwiseAbs().maxCoeff();
  const double scale = phi.cwiseAbs().maxCoeff() * phi.cwiseAbs().maxCoeff();
  std::printf("[invariants] %3d revs: max|Phi^T J Phi - J| = %.2e, / max|Phi|^2 = %.2e\n", GetParam(), defect,
              defect / scale);
  EXPECT_LT(defect / scale, 10 * eps);
}

// The specific energy v^2/2 - mu/r is kept to about the tolerance (measured 1.8e-15, 1.1e-14,
// 1.1e-14 relative after 1, 10, 100 revolutions).
TEST_P(SeedOrbitInvariants, EnergyIsConserved) {
  const sens::Result& r = seed_run(GetParam());
  const Vec x0 = seed_state();
  const double drift = std::abs(energy(r.xf) - energy(x0)) / std::abs(energy(x0));
  std::printf("[invariants] %3d revs: relative energy drift %.2e\n", GetParam(), drift);
  EXPECT_LT(drift, 1e-13 * GetParam());
}

// Psi_ijk = Psi_ikj exactly: the backend integrates the symmetric half.
TEST_P(SeedOrbitInvariants, SttIsExactlySymmetric) {
  const sens::Result& r = seed_run(GetParam());
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < j; ++k) ASSERT_EQ(r.stt[i * 36 + j * 6 + k], r.stt[i * 36 + k * 6 + j]) << i << j << k;
}

INSTANTIATE_TEST_SUITE_P(Revolutions, SeedOrbitInvariants, ::testing::Values(1, 10, 100),
                         [](const auto& tp) { return std::to_string(tp.param) + "revs"; });

// The explicit rhs mode (f_x and f_xx formed, Eq. 2-3 as matrix products) keeps the STT exactly
// symmetric too, and agrees with the directional mode to rounding.
TEST(SeedOrbit, ExplicitRhsSttIsExactlySymmetricAndMatchesDirectional) {
  const sens::Result r = propagate_variational(seed_state(), seed_period(), 2, 1e-14, {{"rhs", "explicit"}});
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < j; ++k) ASSERT_EQ(r.stt[i * 36 + j * 6 + k], r.stt[i * 36 + k * 6 + j]) << i << j << k;
  const sens::Result& d = seed_run(1);
  const double e1 = max_rel_diff(r.stm, d.stm), e2 = max_rel_diff(r.stt, d.stt);
  std::printf("[invariants] 1 rev: explicit vs directional rhs: stm %.2e, stt %.2e\n", e1, e2);
  EXPECT_EQ(r.xf, d.xf);
  EXPECT_TRUE(near_rel_lt("stm", r.stm, d.stm, 1e-13));
  EXPECT_TRUE(near_rel_lt("stt", r.stt, d.stt, 1e-13));
}

// Perturbed re-propagation over one revolution (seed Eq. 1), d from (0.25 km, 0.2 m/s) to
// (2 km, 1.8 m/s). With e1 = |dx - Phi d| (the
// first-order residual, O(|d|^2)) and e2 = |dx - Phi d - 1/2 Psi[d, d]| (O(|d|^3)), e2 << e1 and
// e2 grows eightfold when d doubles.
TEST(SeedOrbit, PerturbedRepropagationIsSecondOrderAccurate) {
  const Vec x0 = seed_state();
  const double tf = seed_period();
  const sens::Result& r = seed_run(1);
  const Vec dir = {1.0, -0.7, 0.4, 0.9e-3, 0.6e-3, -0.8e-3};  // km and km/s
  std::vector<double> e1s, e2s;
  for (double scale : {0.25, 0.5, 1.0, 2.0}) {
    Vec d(6), xp = x0;
    for (int j = 0; j < 6; ++j) {
      d[j] = scale * dir[j];
      xp[j] += d[j];
    }
    const sens::Result p = propagate_variational(xp, tf, 0);
    double e1 = 0.0, e2 = 0.0;
    for (int i = 0; i < 6; ++i) {
      double lin = 0.0, quad = 0.0;
      for (int j = 0; j < 6; ++j) {
        lin += r.stm[i * 6 + j] * d[j];
        for (int k = 0; k < 6; ++k) quad += r.stt[i * 36 + j * 6 + k] * d[j] * d[k];
      }
      const double dx = p.xf[i] - r.xf[i];
      e1 = nan_max(e1, std::abs(dx - lin));
      e2 = nan_max(e2, std::abs(dx - lin - 0.5 * quad));
    }
    std::printf("[invariants] |d| x %.2f: first-order residual %.3e, second-order residual %.3e\n", scale, e1, e2);
    e1s.push_back(e1);
    e2s.push_back(e2);
    EXPECT_LT(e2, 2e-2 * e1);
  }
  for (std::size_t s = 1; s < e2s.size(); ++s) {
    const double ratio1 = e1s[s] / e1s[s - 1], ratio2 = e2s[s] / e2s[s - 1];
    EXPECT_NEAR(ratio1, 4.0, 0.5) << "first-order residual should scale like |d|^2";
    EXPECT_NEAR(ratio2, 8.0, 1.5) << "second-order residual should scale like |d|^3";
  }
}

}  // namespace
