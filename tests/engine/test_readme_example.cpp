// The README's "write a model" example, compiled and run: the text between the README-EXAMPLE
// markers is what the README quotes. A harmonic oscillator x'' = -k x, written once, wrapped with
// sens::ModelDynamics and propagated with the variational backend; its STM has the closed form
//   Phi(t) = [[cos wt, sin wt / w], [-w sin wt, cos wt]],  w = sqrt(k).
#include <gtest/gtest.h>

#include <cmath>
#include <sens/backends/variational.hpp>
#include <sens/engine.hpp>
#include <sens/model.hpp>
#include <sens/model_adapter.hpp>

// README-EXAMPLE-BEGIN
struct Oscillator {
  static constexpr const char* name = "oscillator";
  static constexpr const char* description = "harmonic oscillator x'' = -k x";
  static constexpr int state_dim = 2;  // (x, v)
  static constexpr int control_dim = 0;
  static constexpr int param_count = 1;
  static constexpr sens::ParamSpec params[param_count] = {{"k", 1.0, "1/s^2", "stiffness over mass"}};
  static constexpr sens::StateLayout layout = sens::StateLayout::generic;

  // One templated right-hand side serves every derivative method (double, complex, dual, ...).
  template <class T>
  SENS_HD static void rhs(double /*t*/, const T* x, const T* /*u*/, const double* p, T* dxdt) {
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

  // Order 2: a linear system has a zero STT.
  problem.order = 2;
  const sens::Result second = sens::propagate(model, *backend, problem);
  ASSERT_EQ(second.stt.size(), 8u);
  for (double v : second.stt) EXPECT_EQ(v, 0.0);
}

}  // namespace
