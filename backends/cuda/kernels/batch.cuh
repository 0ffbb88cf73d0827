// sens backend `cuda`: the GPU batch kernel, compiled at run time by NVRTC (never by the host
// compiler), one module per model source and order, beside the per-step kernels (step_maps.cuh).
//
// The host (backends/cuda/src/nvrtc_compile.cpp) prepends, before including this file:
//   #define SENS_CUDA_ORDER 1 | 2     the sensitivity order (Dual or HyperDual numbers)
//   #define SENS_CUDA_N  n            state dimension of the model
//   #define SENS_CUDA_W  n + m        extended dimension (controls held constant)
//   #define SENS_CUDA_METHOD k        the integration method, int(sens::Method): 0 RK8(7)13M, 1 Verner 9(8)
//   #include "sens_model.hpp"         the model's own header text (Dynamics::device_source())
//   using SensModel = <type>;         its C++ type (Dynamics::device_type_name())
//
// sens_batch: a persistent kernel (as many threads as the device holds at once, see
// src/batch_run.cpp); each thread takes the next row of the chunk from the counter a.next when its
// trajectory ends, and integrates it whole, adaptively, with the integrator's own step and
// controller (batch_kernel.hpp). IEEE double throughout (--fmad=false, no fast-math).
#include <sens/cuda/batch_kernel.hpp>
#include <sens/cuda/tableau_of.hpp>

static_assert(SensModel::state_dim == SENS_CUDA_N, "model state dimension differs from the host's");
static_assert(SensModel::state_dim + SensModel::control_dim == SENS_CUDA_W,
              "model control dimension differs from the host's");

using SensBatchArgs = sens::cuda_kernels::BatchArgs;

extern "C" __global__ void sens_batch(const SensBatchArgs a) {
  sens::cuda_kernels::BatchWorker<SensModel, SENS_CUDA_N, SENS_CUDA_W, SENS_CUDA_ORDER, SensTableau> worker;
  worker.run(a, [&]() -> long long { return static_cast<long long>(atomicAdd(a.next, 1ULL)); });
}
