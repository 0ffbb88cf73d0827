// The fixed part of a model struct (sens/model.hpp) for the small models the tests write inline:
// StateDim state components, no controls, no parameters, a generic state, and no per-CPU copies of
// its derivative-scalar rhs (host_clones = false: a test model is compiled in its test file and is
// not timed). A test model adds its name, description and right-hand side:
//
//   struct Decay : sens_test::GenericModel<1> {
//     static constexpr const char* name = "decay";
//     static constexpr const char* description = "y' = -y";
//     template <class T>
//     static void rhs(double, const T* x, const T*, const double*, T* dxdt) { dxdt[0] = -x[0]; }
//   };
#pragma once

#include <sens/model.hpp>

namespace sens_test {

template <int StateDim>
struct GenericModel {
  static constexpr int state_dim = StateDim, control_dim = 0, param_count = 0;
  static constexpr sens::ParamSpec params[1] = {{"unused", 0.0, "", ""}};
  static constexpr sens::StateLayout layout = sens::StateLayout::generic;
  static constexpr bool host_clones = false;
};

}  // namespace sens_test
