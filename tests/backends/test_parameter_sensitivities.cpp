// Sensitivities to model parameters (Problem::wrt, Result::dxf_dp) and the second derivatives over
// the whole input vector z = (x0, u, p_wrt) (Result::d2xf_dz2): against central
// differences of whole propagations (independent of the engine's derivative code), between
// backends, and d2xf_dz2's x0 block against stt bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sens/model_adapter.hpp>
#include <string>
#include <vector>

#include "backend_cases.hpp"
#include "sens_test/compare.hpp"
#include "sens_test/reference_orbit.hpp"

namespace {

using namespace sens_test;

struct WrtCase {
  std::string model, param;
  double rel_step;  // for the central difference of the propagation
};

sens::Problem wrt_problem(const ModelCase& mc, const std::string& param, int order) {
  sens::Problem p;
  p.x0 = mc.x0;
  p.u = mc.u;
  p.tf = mc.tf;
  p.order = order;
  p.integrator.rtol = p.integrator.atol = mc.tol;
  p.wrt = {param};
  return p;
}

// d xf / d p by a Richardson-extrapolated central difference of whole propagations (each one
// adaptive, state only): (4 D(h/2) - D(h)) / 3, D(h) = (xf(p + h) - xf(p - h)) / 2h.
Vec central_difference_of_propagation(const ModelCase& mc, const std::string& param, double rel_step) {
  const sens::Dynamics& d = *mc.dynamics;
  const int k = sens::parameter_index(d, param);
  const double p0 = sens::default_parameters(d)[static_cast<std::size_t>(k)];
  auto xf_at = [&](double value) {
    sens::Problem p = wrt_problem(mc, param, 0);
    p.wrt.clear();
    sens::set_parameter(p, d, param, value);
    return sens::propagate(d, backend_of("variational"), p).xf;
  };
  auto diff = [&](double h) {
    Vec a = xf_at(p0 + h), b = xf_at(p0 - h);
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = (a[i] - b[i]) / (2 * h);
    return a;
  };
  const double h = rel_step * std::abs(p0);
  Vec d1 = diff(h), d2 = diff(h / 2);
  for (std::size_t i = 0; i < d1.size(); ++i) d1[i] = (4 * d2[i] - d1[i]) / 3;
  return d1;
}

class ParameterSensitivity : public ::testing::TestWithParam<WrtCase> {};

TEST_P(ParameterSensitivity, MatchesACentralDifferenceOfThePropagationAndEveryBackendAgrees) {
  const WrtCase& c = GetParam();
  const ModelCase mc = model_case(c.model);
  const sens::Result dual = run_problem(mc, "dual", {}, wrt_problem(mc, c.param, 1));
  ASSERT_EQ(dual.q, 1);
  ASSERT_TRUE(sized_and_finite("dxf_dp", dual.dxf_dp, dual.xf.size()));
  const Vec fd = central_difference_of_propagation(mc, c.param, c.rel_step);
  // Two different discrete maps (adaptive meshes at p +- h) against the derivative of one: the
  // agreement is that of the integration error, ~1e-8 relative here.
  EXPECT_TRUE(near_rel("dual dxf_dp vs central difference of propagations", dual.dxf_dp, fd, 1e-6));

  struct Other {
    const char* backend;
    Options options;
    int order;
    double tol;
  };
  const Other others[] = {{"variational", {{"rhs", "directional"}}, 1, 0.0},
                          {"variational", {{"rhs", "explicit"}}, 2, 1e-12},
                          {"hyperdual", {}, 2, 0.0},
                          {"hyperdual", {{"mode", "pairs"}}, 2, 1e-12},
                          {"complex-step", {}, 1, 1e-12},
                          {"finite-difference", {}, 1, 1e-6}};
  for (const Other& o : others) {
    SCOPED_TRACE(std::string(o.backend) + (o.options.empty() ? "" : " " + o.options.begin()->second));
    const sens::Result r = run_problem(mc, o.backend, o.options, wrt_problem(mc, c.param, o.order));
    EXPECT_EQ(r.xf, dual.xf);
    EXPECT_TRUE(near_rel("dxf_dp", r.dxf_dp, dual.dxf_dp, o.tol));
    EXPECT_TRUE(near_rel("stm", r.stm, dual.stm, o.tol == 0.0 ? 0.0 : 1e-6));
  }
}

INSTANTIATE_TEST_SUITE_P(Models, ParameterSensitivity,
                         ::testing::Values(WrtCase{"two_body", "mu", 1e-4}, WrtCase{"two_body_j2", "j2", 1e-3},
                                           WrtCase{"cr3bp", "mu", 1e-4}),
                         [](const ::testing::TestParamInfo<WrtCase>& case_info) {
                           return case_info.param.model + "_" + case_info.param.param;
                         });

TEST(SecondOrderOverAllInputs, TheStateBlockIsTheSttBitForBitAndThePairsAreSymmetric) {
  for (const char* model : {"two_body_j2", "orbit_raising", "shuttle_reentry"}) {
    SCOPED_TRACE(model);
    const ModelCase mc = model_case(model);
    const std::string param = model == std::string("two_body_j2") ? "j2" : "mu";
    for (const Options& options : {Options{}, Options{{"mode", "pairs"}}}) {
      const sens::Result r = run_problem(mc, "hyperdual", options, wrt_problem(mc, param, 2));
      const int n = r.n, w = r.n + r.m + r.q;
      ASSERT_EQ(r.d2xf_dz2.size(), static_cast<std::size_t>(n) * w * w);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < w; ++j)
          for (int k = 0; k < w; ++k) {
            const double v = r.d2xf_dz2[(static_cast<std::size_t>(i) * w + j) * w + k];
            ASSERT_EQ(v, r.d2xf_dz2[(static_cast<std::size_t>(i) * w + k) * w + j]) << i << " " << j << " " << k;
            if (j < n && k < n) {
              ASSERT_EQ(v, r.stt[(static_cast<std::size_t>(i) * n + j) * n + k]);
            }
          }
    }
  }
}

TEST(SecondOrderOverAllInputs, TheParameterBlockMatchesADifferenceOfTheFirstDerivatives) {
  // d2 xf / dp2 against a central difference of dxf_dp (dual) in p: independent of the hyper-dual
  // second-order arithmetic.
  const ModelCase mc = model_case("two_body");
  const sens::Result r = run_problem(mc, "hyperdual", {}, wrt_problem(mc, "mu", 2));
  const int n = r.n, w = n + 1;
  const double mu = sens::default_parameters(*mc.dynamics)[0], h = 1e-3 * mu;
  auto dxf_dp_at = [&](double value) {
    sens::Problem p = wrt_problem(mc, "mu", 1);
    sens::set_parameter(p, *mc.dynamics, "mu", value);
    return sens::propagate(*mc.dynamics, backend_of("dual"), p).dxf_dp;
  };
  // Richardson-extrapolated: (4 D(h/2) - D(h)) / 3, D(h) = (g(mu + h) - g(mu - h)) / 2h, error O(h^4).
  const Vec a = dxf_dp_at(mu + h), b = dxf_dp_at(mu - h), a2 = dxf_dp_at(mu + h / 2), b2 = dxf_dp_at(mu - h / 2);
  Vec pp(static_cast<std::size_t>(n)), ppd(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    pp[i] = (4 * (a2[i] - b2[i]) / h - (a[i] - b[i]) / (2 * h)) / 3;
    ppd[i] = r.d2xf_dz2[(static_cast<std::size_t>(i) * w + n) * w + n];
  }
  EXPECT_TRUE(near_rel("d2xf/dmu2", ppd, pp, 1e-5));
}

TEST(ParameterSensitivityErrors, NameTheParameterTheModelAndTheBackend) {
  const ModelCase mc = model_case("two_body");
  sens::Problem p = wrt_problem(mc, "nu", 1);
  try {
    (void)sens::propagate(*mc.dynamics, backend_of("dual"), p);
    ADD_FAILURE();
  } catch (const sens::Error& e) {
    EXPECT_EQ(e.kind(), sens::ErrorKind::not_found);
    EXPECT_STREQ(e.what(), "model 'two_body' has no parameter 'nu'; its parameters are: mu");
  }
  p.wrt = {"mu", "mu"};
  try {
    (void)sens::propagate(*mc.dynamics, backend_of("dual"), p);
    ADD_FAILURE();
  } catch (const sens::Error& e) {
    EXPECT_STREQ(e.what(), "parameter 'mu' is named twice in wrt");
  }
}

// A model written with `const double* p` (the README's form) has no parameter derivatives.
struct DoubleParameters {
  static constexpr bool host_clones = false;  // a test model: no per-CPU copies (config.hpp)
  static constexpr const char* name = "double_parameters";
  static constexpr int state_dim = 1;
  static constexpr sens::ParamSpec params[] = {{"k", 0.5, "1/s", "decay rate"}};
  template <class T>
  static void rhs(double, const T* x, const T*, const double* p, T* dxdt) {
    dxdt[0] = -p[0] * x[0];
  }
};

TEST(ParameterSensitivityErrors, AModelWithDoubleParametersSaysHowToGetThem) {
  const sens::ModelDynamics<DoubleParameters> d;
  EXPECT_FALSE(d.parameter_derivatives());
  EXPECT_TRUE(sens_in_tree::model("two_body").parameter_derivatives());
  sens::Problem p;
  p.x0 = {1.0};
  p.tf = 1.0;
  p.wrt = {"k"};
  try {
    (void)sens::propagate(d, backend_of("dual"), p);
    ADD_FAILURE();
  } catch (const sens::Error& e) {
    EXPECT_EQ(e.kind(), sens::ErrorKind::unsupported);
    EXPECT_EQ(std::string(e.what()),
              "model 'double_parameters' takes its parameters as double only, so it has no derivatives with "
              "respect to 'k'; write its rhs as template <class T, class P> ... const P* p (sens/model.hpp)");
  }
  // Without wrt it propagates: x(t) = exp(-k t).
  p.wrt.clear();
  const sens::Result r = sens::propagate(d, backend_of("dual"), p);
  EXPECT_NEAR(r.xf[0], std::exp(-0.5), 1e-13);
  EXPECT_NEAR(r.stm[0], std::exp(-0.5), 1e-13);
}

}  // namespace
