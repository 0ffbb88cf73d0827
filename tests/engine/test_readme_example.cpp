// The README's "write a model" example, compiled and run: the text between the README-EXAMPLE
// markers is what the README quotes. A harmonic oscillator x'' = -k x, written once, wrapped with
// sens::ModelDynamics and propagated with the variational backend; its STM has the closed form
//   Phi(t) = [[cos wt, sin wt / w], [-w sin wt, cos wt]],  w = sqrt(k).
#include <gtest/gtest.h>

#include <cmath>
#include <sens/backends/variational.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/model.hpp>
#include <sens/model_adapter.hpp>

// README-EXAMPLE-BEGIN
struct Oscillator {
  static constexpr const char* name = "oscillator";
  static constexpr const char* description = "harmonic oscillator x'' = -k x";
  static constexpr int state_dim = 2;
  static constexpr int control_dim = 0;  // (the cuda backend reads control_dim and param_count)
  static constexpr int param_count = 1;
  static constexpr sens::ParamSpec params[param_count] = {{"k", 1.0, "1/s^2", "stiffness over mass", sens::positive}};
  static constexpr const char* state_names[state_dim] = {"x", "v"};
  static constexpr const char* state_units[state_dim] = {"m", "m/s"};

  // One templated right-hand side serves every derivative method (double, complex, dual, ...);
  // P is double, or T when the derivatives with respect to the parameters are asked for.
  template <class T, class P>
  SENS_HD static void rhs(double /*t*/, const T* x, const T* /*u*/, const P* p, T* dxdt) {
    dxdt[0] = x[1];
    dxdt[1] = -p[0] * x[0];
  }
};
// README-EXAMPLE-END

namespace {

TEST(ReadmeExample, OscillatorStmMatchesTheClosedForm) {
  // README-USAGE-BEGIN
  const sens::ModelDynamics<Oscillator> model;
  const auto backend = sens::backends::variational::create();

  sens::Problem problem;
  problem.x0 = {1.0, 0.5};
  problem.tf = 1.3;
  problem.order = 1;
  sens::set_parameter(problem, model, "k", 4.0);  // the others keep their defaults
  const sens::Result result = sens::propagate(model, *backend, problem);
  // result.xf: the final state; result.stm[i * n + j] = d xf_i / d x0_j
  // README-USAGE-END

  const double w = 2.0, t = 1.3, c = std::cos(w * t), s = std::sin(w * t);
  ASSERT_EQ(result.stm.size(), 4u);
  EXPECT_NEAR(result.stm[0], c, 1e-12);
  EXPECT_NEAR(result.stm[1], s / w, 1e-12);
  EXPECT_NEAR(result.stm[2], -w * s, 1e-12);
  EXPECT_NEAR(result.stm[3], c, 1e-12);
  // The motion is linear: xf = Phi x0.
  EXPECT_NEAR(result.xf[0], c * 1.0 + s / w * 0.5, 1e-12);
  EXPECT_NEAR(result.xf[1], -w * s * 1.0 + c * 0.5, 1e-12);
  EXPECT_GT(result.steps, 0);

  // The optional members: names and units, and the range that refuses k <= 0.
  EXPECT_EQ(model.state_name(1), "v");
  EXPECT_EQ(model.state_unit(1), "m/s");
  EXPECT_THROW(sens::set_parameter(problem, model, "k", 0.0), sens::Error);

  // The sensitivity to k (template <class T, class P>): x(t) = x0 cos wt + (v0 / w) sin wt with
  // w = sqrt(k), so dx/dk = dx/dw / (2 w), dx/dw = -x0 t sin wt + v0 (t cos wt / w - sin wt / w^2).
  problem.wrt = {"k"};
  const sens::Result dk = sens::propagate(model, *backend, problem);
  ASSERT_EQ(dk.dxf_dp.size(), 2u);
  const double dx_dw = -1.0 * t * s + 0.5 * (t * c / w - s / (w * w));
  const double dv_dw = -1.0 * (s + w * t * c) - 0.5 * t * s;  // v(t) = -x0 w sin wt + v0 cos wt
  EXPECT_NEAR(dk.dxf_dp[0], dx_dw / (2.0 * w), 1e-11);
  EXPECT_NEAR(dk.dxf_dp[1], dv_dw / (2.0 * w), 1e-11);
  problem.wrt.clear();

  // Order 2: a linear system has a zero STT.
  problem.order = 2;
  const sens::Result second = sens::propagate(model, *backend, problem);
  ASSERT_EQ(second.stt.size(), 8u);
  for (double v : second.stt) EXPECT_EQ(v, 0.0);
}

}  // namespace
