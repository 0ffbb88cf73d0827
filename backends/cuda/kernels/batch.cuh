// sens backend `cuda`: the GPU batch kernel, compiled at run time by NVRTC (never by the host
// compiler), one module per model source and order, beside the per-step kernels (step_maps.cuh).
//
// The host (backends/cuda/src/nvrtc_compile.cpp) prepends, before including this file:
//   #define SENS_CUDA_ORDER 1 | 2     the sensitivity order (Dual or HyperDual numbers)
//   #define SENS_CUDA_N  n            state dimension of the model
//   #define SENS_CUDA_W  n + m        extended dimension (controls held constant)
//   #define SENS_CUDA_METHOD k        the integration method, int(sens::Method): 0 RK8(7)13M, 1 Verner 9(8)
//   #define SENS_CUDA_BATCH_GROUP g   1: the group kernel, 0: the thread kernel (one module each)
//   #include "sens_model.hpp"         the model's own header text (Dynamics::device_source())
//   using SensModel = <type>;         its C++ type (Dynamics::device_type_name())
//
// Two persistent kernels, one per module (as many threads as the device holds at once, see src/batch_run.cpp),
// IEEE double throughout (--fmad=false, no fast-math), the same results bit for bit:
//   sens_batch_group  (the default) a group of group_lanes(order) threads per trajectory, its
//                     workspace in dynamic shared memory (group_kernel.hpp); lane 0 of a group
//                     takes the next row from the counter a.next when its trajectory ends and
//                     hands it to the others;
//   sens_batch        one thread per trajectory, its workspace in local memory (batch_kernel.hpp).
#include <sens/cuda/batch_kernel.hpp>
#include <sens/cuda/group_kernel.hpp>
#include <sens/cuda/tableau_of.hpp>

static_assert(SensModel::state_dim == SENS_CUDA_N, "model state dimension differs from the host's");
static_assert(SensModel::state_dim + SensModel::control_dim == SENS_CUDA_W,
              "model control dimension differs from the host's");

using SensBatchArgs = sens::cuda_kernels::BatchArgs;

#if !SENS_CUDA_BATCH_GROUP
extern "C" __global__ void sens_batch(const SensBatchArgs a) {
  sens::cuda_kernels::BatchWorker<SensModel, SENS_CUDA_N, SENS_CUDA_W, SENS_CUDA_ORDER, SensTableau> worker;
  worker.run(a, [&]() -> long long { return static_cast<long long>(atomicAdd(a.next, 1ULL)); });
}

#else
extern "C" __global__ void sens_batch_group(const SensBatchArgs a) {
  constexpr int G = sens::cuda_kernels::group_lanes(SENS_CUDA_ORDER);
  using Worker = sens::cuda_kernels::GroupWorker<SensModel, SENS_CUDA_N, SENS_CUDA_W, SENS_CUDA_ORDER, SensTableau, G>;
  extern __shared__ double sens_group_work[];
  const int group = static_cast<int>(threadIdx.x) / G, lane = static_cast<int>(threadIdx.x) % G;
  const int first = (static_cast<int>(threadIdx.x) % 32) / G * G;  // the group's first lane in its warp
  const unsigned mask = G == 32 ? 0xffffffffu : ((1u << G) - 1u) << first;
  Worker worker;
  worker.work = reinterpret_cast<typename Worker::S*>(sens_group_work) + group * Worker::WS;
  worker.lanes.lane = lane;
  worker.lanes.mask = mask;
  worker.run(a, [&]() -> long long {
    unsigned long long r = 0;
    if (lane == 0) r = atomicAdd(a.next, 1ULL);
    return static_cast<long long>(__shfl_sync(mask, r, 0, G));
  });
}
#endif
