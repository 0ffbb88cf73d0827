// sens: the closed family of scalar types every model is compiled for.
//
// The abstract Dynamics has one virtual right-hand side per member of this family, so a backend
// picks the scalar it needs at run time and the model's single templated source serves them all.
// Dual and hyper-dual widths run from 1 to SENS_MAX_WIDTH; dispatch_width() turns a run-time
// width (the number of derivative directions) into the compile-time one.
#pragma once

#include <complex>
#include <sens/config.hpp>
#include <sens/error.hpp>
#include <sens/scalar/dual.hpp>
#include <sens/scalar/hyper_dual.hpp>
#include <sens/scalar/hyper_pair.hpp>
#include <sens/scalar/scalar_traits.hpp>
#include <string>
#include <type_traits>
#include <utility>

static_assert(SENS_MAX_WIDTH == 8, "SENS_FOR_EACH_SCALAR lists widths 1..8; update it with SENS_MAX_WIDTH");

// clang-format off
// The scalars that carry derivatives (every member of the family but double).
#define SENS_FOR_EACH_DERIVATIVE_SCALAR(X) \
  X(std::complex<double>)                  \
  X(::sens::HyperPair)                     \
  X(::sens::Dual<1>)                       \
  X(::sens::Dual<2>)                       \
  X(::sens::Dual<3>)                       \
  X(::sens::Dual<4>)                       \
  X(::sens::Dual<5>)                       \
  X(::sens::Dual<6>)                       \
  X(::sens::Dual<7>)                       \
  X(::sens::Dual<8>)                       \
  X(::sens::HyperDual<1>)                  \
  X(::sens::HyperDual<2>)                  \
  X(::sens::HyperDual<3>)                  \
  X(::sens::HyperDual<4>)                  \
  X(::sens::HyperDual<5>)                  \
  X(::sens::HyperDual<6>)                  \
  X(::sens::HyperDual<7>)                  \
  X(::sens::HyperDual<8>)
#define SENS_FOR_EACH_SCALAR(X) \
  X(double)                     \
  SENS_FOR_EACH_DERIVATIVE_SCALAR(X)
// clang-format on

SENS_BEGIN_NAMESPACE

// Calls f(std::integral_constant<int, W>{}) for the run-time width w in [1, SENS_MAX_WIDTH].
template <class F>
decltype(auto) dispatch_width(int w, F&& f) {
  switch (w) {
    case 1:
      return f(std::integral_constant<int, 1>{});
    case 2:
      return f(std::integral_constant<int, 2>{});
    case 3:
      return f(std::integral_constant<int, 3>{});
    case 4:
      return f(std::integral_constant<int, 4>{});
    case 5:
      return f(std::integral_constant<int, 5>{});
    case 6:
      return f(std::integral_constant<int, 6>{});
    case 7:
      return f(std::integral_constant<int, 7>{});
    case 8:
      return f(std::integral_constant<int, 8>{});
    default:
      throw Error(ErrorKind::unsupported, "derivative width must be in the [1, " + std::to_string(SENS_MAX_WIDTH) +
                                              "] range (state plus control components), but a value of " +
                                              std::to_string(w) + " was requested");
  }
}

SENS_END_NAMESPACE
