// sens: what a model header needs. NVRTC-safe (no standard headers): the CUDA backend compiles
// model headers at run time.
//
// A model is ONE struct with a templated right-hand side, written once for every scalar type:
//
//   struct MyModel {
//     static constexpr const char* name = "my_model";
//     static constexpr const char* description = "one line";
//     static constexpr int state_dim = 2, control_dim = 0, param_count = 1;
//     static constexpr sens::ParamSpec params[param_count] = {{"k", 1.0, "1/s^2", "stiffness"}};
//     static constexpr sens::StateLayout layout = sens::StateLayout::generic;
//     template <class T>
//     SENS_HD static void rhs(double t, const T* x, const T* u, const double* p, T* dxdt) {
//       dxdt[0] = x[1];
//       dxdt[1] = -p[0] * x[0];
//     }
//   };
//
// T is double, std::complex<double>, Dual<N>, HyperDual<N> or HyperPair; write constants as
// plain doubles (mixed arithmetic is defined) and call maths functions unqualified (sqrt, sin,
// atan2, ...). Never branch on anything but value(x), so that every scalar follows the same path.
// `u` holds the controls (nullptr-safe to ignore when control_dim == 0); `p` the parameters in the
// order of `params`.
//
// Optionally a model defines outputs y = g(t, x, u) beside its dynamics (path-constraint
// quantities such as a heating rate):
//     static constexpr int output_dim = 1;
//     static constexpr const char* output_names[output_dim] = {"heating_rate"};
//     template <class T> SENS_HD static void outputs(double t, const T* x, const T* u,
//                                                    const double* p, T* y);
#pragma once

#include <sens/config.hpp>
#include <sens/scalar/dual.hpp>
#include <sens/scalar/hyper_dual.hpp>
#include <sens/scalar/hyper_pair.hpp>
#include <sens/scalar/scalar_traits.hpp>

SENS_BEGIN_NAMESPACE

// The values a parameter accepts: [min, max], either end open when its flag is set. The engine
// refuses any other value, naming the parameter and the range.
struct ParamRange {
  double min = -1.7976931348623157e308;  // -DBL_MAX: no lower bound
  double max = 1.7976931348623157e308;   // DBL_MAX: no upper bound
  bool min_open = false;                 // true: min itself is excluded
  bool max_open = false;
};
// A positive value (mu, radii, masses).
inline constexpr ParamRange positive{0.0, 1.7976931348623157e308, true, false};
// Zero or more.
inline constexpr ParamRange non_negative{0.0, 1.7976931348623157e308, false, false};

struct ParamSpec {
  const char* name;
  double default_value;
  const char* unit;
  const char* description;
  ParamRange range = {};  // any finite value unless given
};

// What the state means, for the tools that need it (orbital elements at the command line).
enum class StateLayout {
  generic,
  cartesian_mu,  // x = (r, v) in 3-D Cartesian coordinates about a body whose parameter "mu" is GM
};

SENS_END_NAMESPACE

// value(x) for every scalar, found from a model in any namespace: argument-dependent lookup finds
// the overloads for the sens scalars, and this declaration the one for double (which ADL cannot
// find: double has no namespace).
using ::sens::value;
