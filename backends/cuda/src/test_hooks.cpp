// sens backend `cuda`: the functions the tests and the notes call beside propagate()
// (sens/backends/cuda.hpp): whether a device is usable, the per-step maps of given records on
// the GPU, the generated kernel source, and an NVRTC compile without a device.
#include <cuda_runtime_api.h>

#include <mutex>
#include <sens/backends/cuda.hpp>
#include <sens/sensitivity/compose.hpp>
#include <string>
#include <vector>

#include "buffers.hpp"
#include "cuda_error.hpp"
#include "device_state.hpp"
#include "launch.hpp"
#include "nvrtc_compile.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

bool device_available(std::string* why, int device) {
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess || count == 0 || device >= count) {
    (void)cudaGetLastError();
    if (why) *why = no_device_message(e, count, device);
    return false;
  }
  return true;
}

std::vector<double> device_step_maps(const Dynamics& d, int order, const std::vector<double>& records,
                                     const std::vector<double>& u, const std::vector<double>& params, int device,
                                     std::vector<double>* x_next, Method method) {
  check_width(d);
  DeviceState& ds = device_state(device);
  std::lock_guard<std::mutex> lock(ds.mutex);
  check(cudaSetDevice(device), "cudaSetDevice");
  const Module& mod = ds.module(d, order, method);
  const int n = d.state_dim(), w = n + d.control_dim();
  const int ms = sens::map_size(w, order);
  const long count = static_cast<long>(records.size()) / (n + 2);
  std::vector<double> maps(static_cast<std::size_t>(count) * ms);
  if (count == 0) return maps;
  DeviceBuffer rec, out, xn;
  StepArgs a = make_args(u, params);
  a.count = count;
  a.records = rec.ensure(records.size() * sizeof(double), "step records");
  a.maps = out.ensure(maps.size() * sizeof(double), "per-step maps");
  a.x_next = xn.ensure(static_cast<std::size_t>(count) * n * sizeof(double), "next states");
  check(cudaMemcpy(rec.get(), records.data(), records.size() * sizeof(double), cudaMemcpyHostToDevice), "cudaMemcpy");
  launch_step_maps(mod, a, nullptr);
  check(cudaDeviceSynchronize(), "sens_step_maps");
  check(cudaMemcpy(maps.data(), out.get(), maps.size() * sizeof(double), cudaMemcpyDeviceToHost), "cudaMemcpy");
  if (x_next) {
    x_next->resize(static_cast<std::size_t>(count) * n);
    check(cudaMemcpy(x_next->data(), xn.get(), x_next->size() * sizeof(double), cudaMemcpyDeviceToHost), "cudaMemcpy");
  }
  return maps;
}

std::string kernel_source(const Dynamics& d, int order, Method method) {
  return generate_source(d, order, Kernels::step_maps, method);
}

long compile_only(const Dynamics& d, int order, int arch, std::string* log, bool verbose, Method method) {
  Compiled c = compile(d, order, arch, verbose, true, Kernels::step_maps, method);
  if (log) *log = c.log;
  return static_cast<long>(c.cubin.size());
}

long compile_batch_only(const Dynamics& d, int order, int arch, std::string* log, bool verbose, Method method) {
  Compiled c = compile(d, order, arch, verbose, true, Kernels::batch_group, method);
  if (log) *log = c.log;
  return static_cast<long>(c.cubin.size());
}

long compile_thread_batch_only(const Dynamics& d, int order, int arch, std::string* log, bool verbose, Method method) {
  Compiled c = compile(d, order, arch, verbose, true, Kernels::batch_thread, method);
  if (log) *log = c.log;
  return static_cast<long>(c.cubin.size());
}

std::string batch_kernel_source(const Dynamics& d, int order, Method method) {
  return generate_source(d, order, Kernels::batch_group, method);
}

}  // namespace backends::cuda
SENS_END_NAMESPACE
