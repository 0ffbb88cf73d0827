// The assembled derivatives of the transcription against independent references:
//  * the sparse Jacobian (Eq. 37, every Jac_Du scheme) and the objective gradient against a dense
//    complex-step Jacobian of the whole constraint vector C = (J | F | G) of Eq. 35, at random
//    points (complex step of the full vector: no D~/node/tf split is involved);
//  * the exact hyper-dual Hessian of the Lagrangian against central differences of the
//    Lagrangian's gradient sigma grad J + Jac^T lambda.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <ostream>
#include <random>
#include <sens/ocp/problems.hpp>
#include <sens/ocp/transcription.hpp>
#include <vector>

#include "ocp_test_models.hpp"
#include "sens_test/compare.hpp"

using namespace sens::ocp;

namespace {

using sens_test::nan_max;  // std::max(worst, NaN) would keep `worst`

// A random point around the cold start: every variable moved by up to 5 % of its typical size.
std::vector<double> random_point(const Transcription& tr, unsigned seed) {
  std::vector<double> z = tr.cold_start();
  std::vector<double> lo(tr.num_variables()), hi(tr.num_variables()), glo(tr.num_constraints()),
      ghi(tr.num_constraints());
  tr.bounds(lo.data(), hi.data(), glo.data(), ghi.data());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto sc = tr.automatic_scaling(z.data());
  for (int k = 0; k < tr.num_variables(); ++k) z[k] += 0.05 * u(rng) / sc.variables[k];
  return z;
}

// Dense (1 + m) x nv complex-step Jacobian of C(z).
std::vector<double> dense_complex_step(const Transcription& tr, const std::vector<double>& z) {
  const int nv = tr.num_variables(), rows = 1 + tr.num_constraints();
  std::vector<double> jac(static_cast<std::size_t>(rows) * nv);
  std::vector<std::complex<double>> zc(z.begin(), z.end()), c(rows);
  for (int k = 0; k < nv; ++k) {
    const double h = 1e-40 * std::max(1.0, std::fabs(z[k]));
    zc[k] = {z[k], h};
    tr.constraint_vector(zc.data(), c.data());
    for (int r = 0; r < rows; ++r) jac[static_cast<std::size_t>(r) * nv + k] = c[r].imag() / h;
    zc[k] = z[k];
  }
  return jac;
}

// The transcription's own assembly, as a dense (1 + m) x nv matrix (duplicates summed).
std::vector<double> dense_assembled(const Transcription& tr, const std::vector<double>& z) {
  const int nv = tr.num_variables(), rows = 1 + tr.num_constraints();
  std::vector<double> jac(static_cast<std::size_t>(rows) * nv, 0.0);
  tr.objective_gradient(z.data(), jac.data());
  std::vector<double> v(tr.jacobian_rows().size());
  tr.jacobian_values(z.data(), v.data());
  for (std::size_t e = 0; e < v.size(); ++e)
    jac[static_cast<std::size_t>(1 + tr.jacobian_rows()[e]) * nv + tr.jacobian_cols()[e]] += v[e];
  return jac;
}

// max over rows of max_k |A_rk - B_rk| / max(max_k |B_rk| * typical_k, tiny), entries weighted
// by the variables' typical magnitudes so that a row mixing ft and rad is judged fairly; NaN if any
// entry is NaN (sens_test::nan_max).
double worst_row_error(const Transcription& tr, const std::vector<double>& z, const std::vector<double>& a,
                       const std::vector<double>& b) {
  const int nv = tr.num_variables(), rows = 1 + tr.num_constraints();
  const auto sc = tr.automatic_scaling(z.data());
  double worst = 0.0;
  for (int r = 0; r < rows; ++r) {
    double mag = 0.0, err = 0.0;
    for (int k = 0; k < nv; ++k) {
      const std::size_t e = static_cast<std::size_t>(r) * nv + k;
      mag = nan_max(mag, std::fabs(b[e]) / sc.variables[k]);
      err = nan_max(err, std::fabs(a[e] - b[e]) / sc.variables[k]);
    }
    if (mag > 0.0)
      worst = nan_max(worst, err / mag);
    else
      worst = nan_max(worst, err);
  }
  return worst;
}

struct Case {
  const char* name;
  bool shuttle;
  bool heating;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

OcpProblem make(const Case& c) {
  return c.shuttle ? shuttle_problem(ocp_test::shuttle_dynamics(), c.heating)
                   : orbit_raising_problem(ocp_test::orbit_raising_dynamics());
}

}  // namespace

class OcpDerivatives : public ::testing::TestWithParam<Case> {};

TEST_P(OcpDerivatives, SparseJacobianMatchesDenseComplexStepForEveryScheme) {
  const Case c = GetParam();
  struct Tol {
    JacobianScheme s;
    double tol;
  };
  // Expected accuracy: exact schemes to rounding; central differences to their truncation and
  // rounding error (eps^(2/3), eps^(4/5), eps^(6/7) relative, with headroom).
  const Tol schemes[] = {{JacobianScheme::dual, 1e-13},
                         {JacobianScheme::complex_step, 1e-13},
                         {JacobianScheme::cd3, 1e-6},
                         {JacobianScheme::cd5, 1e-8},
                         {JacobianScheme::cd7, 1e-9}};
  for (unsigned seed : {1u, 2u, 3u}) {
    Transcription tr(make(c), 7);
    const auto z = random_point(tr, seed);
    const auto ref = dense_complex_step(tr, z);
    for (const auto& [scheme, tol] : schemes) {
      tr.set_scheme(scheme);
      const auto got = dense_assembled(tr, z);
      EXPECT_LT(worst_row_error(tr, z, got, ref), tol)
          << c.name << ", scheme " << to_string(scheme) << ", seed " << seed;
    }
  }
}

TEST_P(OcpDerivatives, JacobianPatternHasNoDuplicatesAndCoversEveryNonzero) {
  const Case c = GetParam();
  Transcription tr(make(c), 6);
  const auto z = random_point(tr, 7);
  const int nv = tr.num_variables();
  std::vector<int> count(static_cast<std::size_t>(tr.num_constraints()) * nv, 0);
  for (std::size_t e = 0; e < tr.jacobian_rows().size(); ++e)
    ++count[static_cast<std::size_t>(tr.jacobian_rows()[e]) * nv + tr.jacobian_cols()[e]];
  const auto ref = dense_complex_step(tr, z);
  for (int r = 0; r < tr.num_constraints(); ++r)
    for (int k = 0; k < nv; ++k) {
      const std::size_t e = static_cast<std::size_t>(r) * nv + k;
      EXPECT_LE(count[e], 1);
      if (count[e] == 0) {
        EXPECT_EQ(ref[static_cast<std::size_t>(r + 1) * nv + k], 0.0) << "row " << r << " col " << k;
      }
    }
}

TEST_P(OcpDerivatives, ExactHessianMatchesDifferencesOfTheJacobian) {
  const Case c = GetParam();
  Transcription tr(make(c), 6, JacobianScheme::dual);
  const auto z = random_point(tr, 11);
  const int nv = tr.num_variables(), m = tr.num_constraints();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> lambda(m);
  for (auto& l : lambda) l = u(rng);
  const double sigma = 0.7;
  const std::size_t nnz = tr.jacobian_rows().size();
  // grad_z of sigma J + lambda^T g, from the (exact, dual-number) first derivatives.
  auto lagrangian_gradient = [&](const std::vector<double>& x) {
    std::vector<double> g(nv), v(nnz);
    tr.objective_gradient(x.data(), g.data());
    for (auto& gi : g) gi *= sigma;
    tr.jacobian_values(x.data(), v.data());
    for (std::size_t e = 0; e < nnz; ++e) g[tr.jacobian_cols()[e]] += lambda[tr.jacobian_rows()[e]] * v[e];
    return g;
  };
  const auto sc = tr.automatic_scaling(z.data());
  std::vector<double> fd(static_cast<std::size_t>(nv) * nv);
  for (int k = 0; k < nv; ++k) {
    const double h = 1e-5 / sc.variables[k];
    auto zp = z, zm = z;
    zp[k] += h;
    zm[k] -= h;
    const auto gp = lagrangian_gradient(zp), gm = lagrangian_gradient(zm);
    for (int r = 0; r < nv; ++r) fd[static_cast<std::size_t>(r) * nv + k] = (gp[r] - gm[r]) / (2.0 * h);
  }
  std::vector<double> hv(tr.hessian_rows().size());
  tr.hessian_values(z.data(), sigma, lambda.data(), hv.data());
  std::vector<double> exact(static_cast<std::size_t>(nv) * nv, 0.0);
  for (std::size_t e = 0; e < hv.size(); ++e) {
    const int r = tr.hessian_rows()[e], k = tr.hessian_cols()[e];
    ASSERT_GE(r, k) << "the Hessian pattern must be the lower triangle";
    exact[static_cast<std::size_t>(r) * nv + k] += hv[e];
    if (r != k) exact[static_cast<std::size_t>(k) * nv + r] += hv[e];
  }
  // Compare in scaled variables: H~_rk = H_rk / (s_r s_k).
  double mag = 0.0, err = 0.0;
  for (int r = 0; r < nv; ++r)
    for (int k = 0; k < nv; ++k) {
      const std::size_t e = static_cast<std::size_t>(r) * nv + k;
      const double w = 1.0 / (sc.variables[r] * sc.variables[k]);
      mag = nan_max(mag, std::fabs(exact[e]) * w);
      err = nan_max(err, std::fabs(exact[e] - fd[e]) * w);
    }
  EXPECT_GT(mag, 0.0);
  EXPECT_LT(err / mag, 1e-6) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Problems, OcpDerivatives,
                         ::testing::Values(Case{"orbit_raising", false, false}, Case{"shuttle", true, true},
                                           Case{"shuttle_no_heating", true, false}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(OcpSchemes, ParseAndName) {
  for (const char* s : {"dual", "cd3", "cd5", "cd7", "complex-step"})
    EXPECT_STREQ(to_string(parse_jacobian_scheme(s)), s);
  try {
    (void)parse_jacobian_scheme("cd4");
    FAIL();
  } catch (const sens::Error& e) {
    EXPECT_STREQ(e.what(), "unknown Jacobian scheme 'cd4'; accepted: dual, cd3, cd5, cd7, complex-step");
  }
}

TEST(OcpTranscription, RefusesFewerThanThreeNodes) {
  try {
    Transcription tr(orbit_raising_problem(ocp_test::orbit_raising_dynamics()), 2);
    FAIL();
  } catch (const sens::Error& e) {
    EXPECT_STREQ(e.what(), "the number of nodes must be >= 3, but a value of 2 was given");
  }
}
