#include "cuda_error.hpp"

#include <fmt/format.h>

#include <sens/error.hpp>

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

void fail(cudaError_t e, std::string_view call) {
  throw Error(ErrorKind::device,
              fmt::format("cuda: {} failed: {} ({})", call, cudaGetErrorName(e), cudaGetErrorString(e)));
}

void check_nvrtc(nvrtcResult r, const char* call) {
  if (r != NVRTC_SUCCESS)
    throw Error(ErrorKind::device, fmt::format("cuda: NVRTC {} failed: {}", call, nvrtcGetErrorString(r)));
}

std::string no_device_message(cudaError_t e, int count, int device) {
  if (e != cudaSuccess)
    return fmt::format("no CUDA device or driver is usable (cudaGetDeviceCount: {}: {})", cudaGetErrorName(e),
                       cudaGetErrorString(e));
  if (count == 0) return "no CUDA device is present (cudaGetDeviceCount found 0 devices)";
  return fmt::format("no CUDA device with index {} (option device); {} device(s) present, indices 0..{}", device, count,
                     count - 1);
}

void fail_allocation(cudaError_t e, bool pinned, std::size_t bytes, const char* what) {
  if (e != cudaErrorMemoryAllocation) fail(e, pinned ? "cudaHostAlloc" : "cudaMalloc");
  (void)cudaGetLastError();  // reset the last error, which a failed allocation sets
  if (pinned)
    throw Error(ErrorKind::device,
                fmt::format("cuda: out of pinned host memory: cudaHostAlloc of {} bytes for {} failed", bytes, what));
  std::size_t free_b = 0, total_b = 0;
  (void)cudaMemGetInfo(&free_b, &total_b);
  throw Error(ErrorKind::device, fmt::format("cuda: out of device memory: cudaMalloc of {} bytes for {} failed "
                                             "({} bytes free of {}); try a smaller nsub or fewer streams",
                                             bytes, what, free_b, total_b));
}

}  // namespace backends::cuda
SENS_END_NAMESPACE
