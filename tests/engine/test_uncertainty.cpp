// Uncertainty propagation (uncertainty.hpp): the first- and second-order maps of
// a Gaussian against a flow whose second-order expansion is exact (a quadratic map, with the
// moments worked out by hand), the Gaussian sampler against the moments it should have, and on the
// seed orbit the second-order mean and covariance closer to a Monte Carlo batch than the first-order
// ones.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/variational.hpp>
#include <sens/error.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <sens/uncertainty.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <string>

#include "sens_test/owned_backend.hpp"
#include "sens_test/reference_orbit.hpp"
#include "sens_test/test_model.hpp"

namespace {

using namespace sens;

const sens_test::OwnedBackend hyperdual{backends::hyperdual::create()};
const sens_test::OwnedBackend variational{backends::variational::create()};

// x1' = 0, x2' = x1^2: the flow x1(t) = x1, x2(t) = x2 + t x1^2 is quadratic in the initial state,
// so its second-order expansion is exact, and the integrator (a constant rate) reproduces it.
struct Quadratic : sens_test::GenericModel<2> {
  static constexpr const char* name = "quadratic";
  static constexpr const char* description = "x1' = 0, x2' = x1^2";
  template <class T>
  static void rhs(double /*t*/, const T* x, const T* /*u*/, const double* /*p*/, T* dxdt) {
    dxdt[0] = x[0] * 0.0;
    dxdt[1] = x[0] * x[0];
  }
};

TEST(Uncertainty, SecondOrderIsExactForAQuadraticFlowAndFirstOrderIsNot) {
  const ModelDynamics<Quadratic> d;
  const double m1 = 0.7, m2 = -0.2, t = 2.0;
  Eigen::MatrixXd p0(2, 2);
  p0 << 0.09, 0.02, 0.02, 0.04;
  const double p11 = p0(0, 0), p12 = p0(0, 1), p22 = p0(1, 1);
  Problem p;
  p.x0 = {m1, m2};
  p.t0 = 0.0;
  p.tf = t;
  p.order = 2;
  const UncertaintyResult u = propagate_uncertainty(d, hyperdual, p, p0);
  // By hand, with x1 ~ N(m1, p11): E[x1^2] = m1^2 + p11, Var(x1^2) = 4 m1^2 p11 + 2 p11^2,
  // Cov(x1, x1^2) = 2 m1 p11, Cov(x2, x1^2) = 2 m1 p12.
  const double mean2 = m2 + t * (m1 * m1 + p11);
  const double c12 = p12 + t * 2.0 * m1 * p11;
  const double c22 = p22 + t * t * (4.0 * m1 * m1 * p11 + 2.0 * p11 * p11) + 2.0 * t * 2.0 * m1 * p12;
  EXPECT_NEAR(u.second.mean(0), m1, 1e-14);
  EXPECT_NEAR(u.second.mean(1), mean2, 1e-13);
  EXPECT_NEAR(u.second.covariance(0, 0), p11, 1e-14);
  EXPECT_NEAR(u.second.covariance(0, 1), c12, 1e-13);
  EXPECT_NEAR(u.second.covariance(1, 0), c12, 1e-13);
  EXPECT_NEAR(u.second.covariance(1, 1), c22, 1e-13);
  // First order misses the mean shift t p11 and the 2 t^2 p11^2 of the variance.
  EXPECT_NEAR(u.first.mean(1), m2 + t * m1 * m1, 1e-13);
  EXPECT_NEAR(u.first.covariance(1, 1), c22 - t * t * 2.0 * p11 * p11, 1e-13);
  EXPECT_GT(std::abs(u.first.mean(1) - mean2), 0.1);
}

TEST(Uncertainty, SamplesHaveTheMeanAndCovarianceAskedForAndAreReproducible) {
  Eigen::VectorXd m(3);
  m << 1.0, -2.0, 3.0;
  Eigen::MatrixXd p(3, 3);
  p << 4.0, 1.0, 0.5, 1.0, 2.0, -0.3, 0.5, -0.3, 1.0;
  const std::size_t count = 200000;
  const auto s = gaussian_samples(m, p, count, 42);
  ASSERT_EQ(s.size(), count);
  const Gaussian g = sample_statistics(s);
  // Standard errors: sqrt(P_ii / N) for the mean (~0.0045 for P = 4), about sqrt(2 / N) P for the
  // covariance; 5 of them.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(g.mean(i), m(i), 5.0 * std::sqrt(p(i, i) / count)) << i;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(g.covariance(i, j), p(i, j), 5.0 * std::sqrt((p(i, i) * p(j, j) + p(i, j) * p(i, j)) / count))
          << i << "," << j;
  }
  EXPECT_EQ(gaussian_samples(m, p, 5, 42)[4], s[4]);
  EXPECT_NE(gaussian_samples(m, p, 5, 43)[4], s[4]);
  // The fourth moment of a standard normal coordinate is 3 (Isserlis), which a wrong sampler (a
  // uniform one with the right variance gives 1.8) fails.
  double m4 = 0.0;
  const Eigen::MatrixXd l = p.llt().matrixL();
  for (const auto& x : s) {
    const double z = (l.triangularView<Eigen::Lower>().solve(x - m))(0);
    m4 += z * z * z * z;
  }
  EXPECT_NEAR(m4 / count, 3.0, 0.1);
}

void expect_refused(const Eigen::MatrixXd& p, const std::string& message) {
  Eigen::VectorXd m = Eigen::VectorXd::Zero(2);
  try {
    (void)gaussian_samples(m, p, 3, 1);
    FAIL() << "accepted: " << p;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(Uncertainty, BadCovariancesAreRefused) {
  Eigen::MatrixXd p(2, 2);
  p << 1.0, 0.5, 0.4, 1.0;
  expect_refused(p, "covariance: not symmetric: entry (1, 2) is 0.5 but (2, 1) is 0.40000000000000002");
  p << 1.0, 2.0, 2.0, 1.0;
  expect_refused(p,
                 "covariance: not positive definite (its Cholesky factorisation failed); a zero variance needs a tiny "
                 "positive one instead");
  p << 1.0, NAN, NAN, 1.0;
  expect_refused(p, "covariance: entry (1, 2) is nan; expected a finite number");
  expect_refused(Eigen::MatrixXd::Identity(3, 3),
                 "covariance: expected 2 x 2 (the state dimension), but 3 x 3 was given");
}

// The seed orbit with sigma = 1 km and 1 m/s per axis, after 2 revolutions: the cloud (sigmas of
// 100 to 200 km at periapsis) bends along the orbit, and the second-order mean and covariance are
// closer to a Monte Carlo batch of 10^4 samples than the first-order ones. Distances are measured
// in the samples' own metric (whitened by their covariance, L L^T = P_mc), so that the along-track
// direction, whose sampling noise is tens of km, does not hide the others:
//   mean: |L^-1 (m - m_mc)|,   covariance: |L^-1 P L^-T - I|_F.
// Measured (seed 2006): mean 0.705 (first) vs 0.031 (second), covariance 1.22 vs 0.71; the
// sampling noise of both is below 0.1 at 10^4 samples.
TEST(Uncertainty, SecondOrderIsCloserToMonteCarloThanFirstOrderOnTheSeedOrbit) {
  const sens::Dynamics& d = sens_in_tree::model("two_body");
  Problem p;
  p.x0 = sens_test::seed_state();
  p.tf = 2.0 * sens_test::seed_period();
  p.order = 2;
  Eigen::MatrixXd p0 = Eigen::MatrixXd::Zero(6, 6);
  for (int i = 0; i < 3; ++i) p0(i, i) = 1.0;   // km^2
  for (int i = 3; i < 6; ++i) p0(i, i) = 1e-6;  // (km/s)^2
  UncertaintyOptions o;
  o.monte_carlo = 10000;
  o.seed = 2006;
  o.sampler = &static_cast<const SensitivityBackend&>(variational);
  const UncertaintyResult u = propagate_uncertainty(d, hyperdual, p, p0, o);
  ASSERT_EQ(u.samples, 10000u);
  ASSERT_EQ(u.failed, 0u);
  const Gaussian& mc = u.monte_carlo;
  const Eigen::MatrixXd l = mc.covariance.llt().matrixL();
  auto mean_distance = [&](const Eigen::VectorXd& m) {
    return (l.triangularView<Eigen::Lower>().solve(m - mc.mean)).norm();
  };
  auto covariance_distance = [&](const Eigen::MatrixXd& c) {
    const Eigen::MatrixXd a = l.triangularView<Eigen::Lower>().solve(c);
    const Eigen::MatrixXd w = l.triangularView<Eigen::Lower>().solve(a.transpose());
    return (w - Eigen::MatrixXd::Identity(6, 6)).norm();
  };
  const double mean1 = mean_distance(u.first.mean), mean2 = mean_distance(u.second.mean);
  const double cov1 = covariance_distance(u.first.covariance), cov2 = covariance_distance(u.second.covariance);
  std::printf("whitened distance to Monte Carlo: mean first %.4g, second %.4g; covariance first %.4g, second %.4g\n",
              mean1, mean2, cov1, cov2);
  EXPECT_LT(mean2, 0.2 * mean1);
  EXPECT_LT(cov2, 0.75 * cov1);
  // The first-order mean is the nominal final state, the second-order one is shifted from it.
  EXPECT_EQ(u.first.mean, u.nominal.xf_vector());
  EXPECT_GT((u.second.mean - u.first.mean).head(3).norm(), 1.0);
}

}  // namespace
