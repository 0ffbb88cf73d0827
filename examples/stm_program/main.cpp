// stm_program: loads a model and a backend plugin with sens::Registry, propagates one revolution
// of a circular low Earth orbit (400 km up, inclined 51.6 deg) and prints the state transition
// matrix and its determinant.
//
//   stm_program [MODEL [BACKEND]]       names (found on the plugin search path) or paths to .so
//                                       files; defaults two_body and variational
//
// The model's state must be Cartesian position and velocity about a body whose parameter `mu` is
// GM (StateLayout::cartesian_mu): two_body, two_body_j2 or the drag example. Without drag the flow
// is Hamiltonian and det(STM) = 1 to rounding; drag contracts phase-space volume, det(STM) < 1.
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>
#include <sens/elements.hpp>
#include <sens/engine.hpp>
#include <sens/plugin/registry.hpp>
#include <stdexcept>
#include <string>

namespace {

// The default value of the gravitational parameter `mu` of a model whose state is Cartesian
// position and velocity about that body.
double default_mu(const sens::Dynamics& model) {
  if (model.layout() == sens::StateLayout::cartesian_mu) {
    for (const sens::ParamSpec& spec : model.parameter_specs()) {
      if (std::string(spec.name) == "mu") return spec.default_value;
    }
  }
  throw std::invalid_argument("model '" + std::string(model.name()) +
                              "' has no Cartesian state about a body with parameter mu");
}

}  // namespace

int main(int argc, char** argv) try {
  const std::string model_name = argc > 1 ? argv[1] : "two_body";
  const std::string backend_name = argc > 2 ? argv[2] : "variational";

  // README-BEGIN
  const sens::Registry registry;  // searches SENS_PLUGIN_PATH, then the plugins installed with sens
  const auto model = registry.load_model(model_name);  // a name, or a path to a .so
  const auto backend = registry.load_backend(backend_name);

  // One revolution of a circular orbit 400 km above the Earth's equatorial radius.
  const double mu = default_mu(*model), a = 6378.137 + 400.0, deg = std::numbers::pi / 180.0;
  const auto x0 = sens::elements_to_cartesian({.a = a, .e = 0.0, .i = 51.6 * deg}, mu);
  sens::Problem problem;
  problem.x0.assign(x0.begin(), x0.end());
  problem.tf = 2.0 * std::numbers::pi * std::sqrt(a * a * a / mu);
  problem.order = 1;  // the state and the STM
  const sens::Result result = sens::propagate(*model, *backend, problem);
  if (!result.ok()) {
    std::fprintf(stderr, "stm_program: %s\n", result.message.c_str());
    return 2;
  }

  const auto stm = result.stm_matrix();  // d xf / d x0, an n x n Eigen view of result.stm
  std::printf("%s with %s: one revolution, t = %.1f s, %ld steps\nSTM = d xf / d x0:\n",
              std::string(model->name()).c_str(), std::string(backend->name()).c_str(), result.tf, result.steps);
  for (int i = 0; i < stm.rows(); ++i) {
    for (int j = 0; j < stm.cols(); ++j) std::printf(" %13.6e", stm(i, j));
    std::printf("\n");
  }
  const double det = stm.determinant();
  std::printf("det(STM) = %.12f   1 - det(STM) = %.4e\n", det, 1.0 - det);
  // README-END
  return 0;
} catch (const std::exception& e) {  // sens::Error: a plugin not found, a bad input
  std::fprintf(stderr, "stm_program: error: %s\n", e.what());
  return 1;
}
