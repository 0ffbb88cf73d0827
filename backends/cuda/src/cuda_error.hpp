// sens backend `cuda`: CUDA runtime and NVRTC statuses as sens::Error(device), naming the call.
// Nothing in the backend exits or ignores a status, except where a destructor cannot throw.
#pragma once

#include <cuda_runtime_api.h>
#include <nvrtc.h>

#include <cstddef>
#include <sens/config.hpp>
#include <string>
#include <string_view>

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

// Throws Error(device, "cuda: <call> failed: <name> (<text>)").
[[noreturn]] void fail(cudaError_t e, std::string_view call);
// fail() unless e is cudaSuccess.
inline void check(cudaError_t e, const char* call) {
  if (e != cudaSuccess) fail(e, call);
}
// Throws Error(device, "cuda: NVRTC <call> failed: <text>") unless r is NVRTC_SUCCESS.
void check_nvrtc(nvrtcResult r, const char* call);

// Why device `device` cannot be used, given what cudaGetDeviceCount said.
[[nodiscard]] std::string no_device_message(cudaError_t e, int count, int device);

// After cudaMalloc / cudaHostAlloc of `bytes` for `what` returned e: throws Error(device) with the
// memory left on the device for out-of-memory, else as fail().
[[noreturn]] void fail_allocation(cudaError_t e, bool pinned, std::size_t bytes, const char* what);

}  // namespace backends::cuda
SENS_END_NAMESPACE
