// A model written by a Python user for sens.build_model (python/tests/test_build_model.py):
// the harmonic oscillator x'' = -k x, whose STM is known in closed form.
#pragma once

#include <sens/model.hpp>

struct Oscillator {
  static constexpr const char* name = "py_oscillator";
  static constexpr const char* description = "harmonic oscillator x'' = -k x";
  static constexpr int state_dim = 2;
  static constexpr int control_dim = 0;
  static constexpr int param_count = 1;
  static constexpr sens::ParamSpec params[param_count] = {{"k", 4.0, "1/s^2", "stiffness", sens::positive}};
  static constexpr sens::StateLayout layout = sens::StateLayout::generic;
  static constexpr const char* state_names[state_dim] = {"x", "v"};
  static constexpr const char* state_units[state_dim] = {"m", "m/s"};

  template <class T, class P>
  SENS_HD static void rhs(double /*t*/, const T* x, const T* /*u*/, const P* p, T* dxdt) {
    dxdt[0] = x[1];
    dxdt[1] = -p[0] * x[0];
  }
};
