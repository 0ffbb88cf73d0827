// sens backend `cuda`: the argument block of the step-map kernel, the one definition the host
// (backends/cuda/src, as "step_args.hpp") and the NVRTC kernels (step_maps.cuh, as
// <sens/cuda/step_args.hpp>, embedded by backends/gpu_backends.cmake) both compile, so that its
// layout cannot differ between them. NVRTC-safe: no standard header, plain data.
#pragma once

#include <sens/config.hpp>

SENS_BEGIN_NAMESPACE
namespace cuda_kernels {

// The most model parameters the kernels take (they are passed by value, inside StepArgs).
inline constexpr int max_params = 32;

// Passed by value to sens_step_maps. Records are (t_j, h_j, x_j[0..n)) back to back.
struct StepArgs {
  long long count;           // records
  const double* records;     // count * (n + 2), device memory
  double* maps;              // count * map_size(w, order), device memory
  double* x_next;            // count * n (the value parts of the steps), or nullptr
  double p[max_params];      // the model's parameters
  double u[SENS_MAX_WIDTH];  // the constant controls
};

}  // namespace cuda_kernels
SENS_END_NAMESPACE
