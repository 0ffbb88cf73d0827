// Result::rhs_evaluations is the number of times the propagation evaluated the model's right-hand
// side, in any scalar and over every run the backend made: counted here by a model that forwards
// to the in-tree one and counts its calls (sens_test::CountingDynamics), for every CPU backend,
// both methods and both orders, on a model without and one with controls.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "backend_cases.hpp"
#include "sens_test/forwarding_dynamics.hpp"

namespace {

using namespace sens_test;

struct Counted {
  std::string label, backend;
  Options options;
  std::vector<int> orders;
};

TEST(RhsEvaluations, AreTheModelsOwnCountForEveryBackendAndMethod) {
  const std::vector<Counted> backends = {
      {"variational explicit", "variational", {{"rhs", "explicit"}}, {0, 1, 2}},
      {"variational directional", "variational", {{"rhs", "directional"}}, {1, 2}},
      {"dual", "dual", {}, {1}},
      {"hyperdual vector", "hyperdual", {{"mode", "vector"}}, {1, 2}},
      {"hyperdual pairs", "hyperdual", {{"mode", "pairs"}}, {2}},
      {"finite-difference", "finite-difference", {}, {1, 2}},
      {"finite-difference adaptive", "finite-difference", {{"mesh", "adaptive"}}, {1}},
      {"complex-step", "complex-step", {}, {1}},
      {"parallel", "parallel", {}, {1, 2}}};
  for (const char* model : {"two_body", "orbit_raising"}) {
    const ModelCase mc = model_case(model);
    const auto counting = std::make_shared<CountingDynamics>(sens_in_tree::model_ptr(model));
    for (const sens::Method method : {sens::Method::rk87, sens::Method::verner98}) {
      for (const Counted& c : backends) {
        for (const int order : c.orders) {
          sens::Problem pb;
          pb.x0 = mc.x0;
          pb.u = mc.u;
          pb.tf = mc.tf / 4.0;
          pb.order = order;
          pb.integrator.rtol = pb.integrator.atol = 1e-12;
          pb.integrator.method = method;
          pb.options = c.options;
          counting->reset();
          const sens::Result r = sens::propagate(*counting, backend_of(c.backend), pb);
          const std::string what =
              std::string(model) + " " + c.label + " order " + std::to_string(order) + " " + sens::to_string(method);
          ASSERT_TRUE(r.ok()) << what << ": " << r.message;
          EXPECT_GT(r.steps, 2) << what;
          EXPECT_EQ(r.rhs_evaluations, counting->evaluations()) << what;
        }
      }
    }
  }
}

}  // namespace
