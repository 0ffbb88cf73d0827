// sens backend `cuda`: the tableau the generated source asks for. SENS_CUDA_METHOD is the
// int(sens::Method) that backends/cuda/src/nvrtc_compile.cpp writes into the source (so that a
// module of one method never passes for one of the other): SensTableau is its tableau type.
// NVRTC-safe, no standard header.
#pragma once

#include <sens/config.hpp>
#include <sens/integrator/options.hpp>
#include <sens/integrator/rk87_tableau.hpp>
#include <sens/integrator/verner98_tableau.hpp>

#ifndef SENS_CUDA_METHOD
#error "SENS_CUDA_METHOD must be defined by the generated source"
#endif

SENS_BEGIN_NAMESPACE
namespace cuda_kernels {

template <int K>
struct TableauOf {
  static_assert(K == static_cast<int>(Method::rk87), "unknown integration method");
  using type = Rk87Tableau;
};
template <>
struct TableauOf<static_cast<int>(Method::verner98)> {
  using type = Verner98Tableau;
};

}  // namespace cuda_kernels
SENS_END_NAMESPACE

using SensTableau = sens::cuda_kernels::TableauOf<SENS_CUDA_METHOD>::type;
