#include "device_state.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <sens/error.hpp>
#include <sens/integrator/methods.hpp>
#include <utility>

#include "cuda_error.hpp"
#include "nvrtc_compile.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

namespace {

template <class M>
cudaError_t load(M& m, const std::string& cubin) {
  return cudaLibraryLoadData(&m.library, cubin.data(), nullptr, nullptr, 0, nullptr, nullptr, 0);
}

}  // namespace

const Module& DeviceState::module(const Dynamics& d, int order, Method method) {
  const auto t0 = std::chrono::steady_clock::now();
  // The in-memory key: the source text and type identify the model (parameters are arguments).
  std::string mkey =
      fmt::format("{}|{}|{}|{}|", order, to_string(method), d.device_type_name(), d.state_dim() + d.control_dim());
  mkey += d.device_source();
  auto it = m_modules.find(mkey);
  if (it != m_modules.end()) return it->second;
  Compiled c = compile(d, order, arch, false, true, Kernels::step_maps, method);
  Module m;
  cudaError_t e = load(m, c.cubin);
  if (e != cudaSuccess && c.from_cache) {  // a stale or damaged cache entry: compile it again
    (void)cudaGetLastError();
    c = compile(d, order, arch, false, false, Kernels::step_maps, method);
    e = load(m, c.cubin);
  }
  check(e, "cudaLibraryLoadData");
  check(cudaLibraryGetKernel(&m.step, m.library, "sens_step_maps"), "cudaLibraryGetKernel(sens_step_maps)");
  check(cudaLibraryGetKernel(&m.reduce, m.library, "sens_reduce"), "cudaLibraryGetKernel(sens_reduce)");
  check(cudaLibraryGetKernel(&m.chunks, m.library, "sens_chunks"), "cudaLibraryGetKernel(sens_chunks)");
  check(cudaLibraryGetKernel(&m.fold, m.library, "sens_fold"), "cudaLibraryGetKernel(sens_fold)");
  m.compile_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.from_cache = c.from_cache;
  m.cache_note = std::move(c.cache_note);
  return m_modules.emplace(std::move(mkey), std::move(m)).first->second;
}

const BatchModule& DeviceState::batch_module(const Dynamics& d, int order, Method method, bool group) {
  const auto t0 = std::chrono::steady_clock::now();
  const Kernels kind = group ? Kernels::batch_group : Kernels::batch_thread;
  const char* kernel_name = group ? "sens_batch_group" : "sens_batch";
  std::string mkey = fmt::format("{}|{}|{}|{}|{}|", kernel_name, order, to_string(method), d.device_type_name(),
                                 d.state_dim() + d.control_dim());
  mkey += d.device_source();
  auto it = m_batch_modules.find(mkey);
  if (it != m_batch_modules.end()) return it->second;
  Compiled c = compile(d, order, arch, false, true, kind, method);
  BatchModule m;
  cudaError_t e = load(m, c.cubin);
  if (e != cudaSuccess && c.from_cache) {  // a stale or damaged cache entry: compile it again
    (void)cudaGetLastError();
    c = compile(d, order, arch, false, false, kind, method);
    e = load(m, c.cubin);
  }
  check(e, "cudaLibraryLoadData (batch kernel)");
  check(cudaLibraryGetKernel(&m.kernel, m.library, kernel_name), "cudaLibraryGetKernel (batch kernel)");
  m.compile_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.from_cache = c.from_cache;
  m.cache_note = std::move(c.cache_note);
  return m_batch_modules.emplace(std::move(mkey), std::move(m)).first->second;
}

BatchSlot& DeviceState::batch_slot(int k) {
  while (static_cast<int>(m_batch_slots.size()) <= k) {
    BatchSlot s;
    s.stream = make_stream();
    s.start = make_event(cudaEventDefault);
    s.after_kernel = make_event(cudaEventDefault);
    s.done = make_event(cudaEventDefault);
    m_batch_slots.push_back(std::move(s));
  }
  return m_batch_slots[static_cast<std::size_t>(k)];
}

LaunchEvents& DeviceState::launch_events(std::size_t k) {
  while (m_events.size() <= k)
    m_events.push_back({make_event(cudaEventDefault), make_event(cudaEventDefault), make_event(cudaEventDefault),
                        make_event(cudaEventDefault)});
  return m_events[k];
}

Slot& DeviceState::slot(int k) {
  while (static_cast<int>(m_slots.size()) <= k) {
    Slot s;
    s.stream = make_stream();
    s.copied = make_event(cudaEventDisableTiming);
    m_slots.push_back(std::move(s));
  }
  return m_slots[static_cast<std::size_t>(k)];
}

DeviceState& device_state(int device) {
  static std::mutex registry_mutex;
  static auto* states = new std::map<int, DeviceState*>();  // never destroyed (no CUDA call at exit)
  std::lock_guard<std::mutex> lock(registry_mutex);
  auto it = states->find(device);
  if (it != states->end()) return *it->second;
  const auto t0 = std::chrono::steady_clock::now();
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess || count == 0 || device >= count) {
    (void)cudaGetLastError();
    throw Error(ErrorKind::device, "backend 'cuda': " + no_device_message(e, count, device));
  }
  check(cudaSetDevice(device), "cudaSetDevice");
  cudaDeviceProp prop{};
  check(cudaGetDeviceProperties(&prop, device), "cudaGetDeviceProperties");
  auto s = std::make_unique<DeviceState>();
  s->index = device;
  s->arch = prop.major * 10 + prop.minor;
  s->sms = std::max(1, prop.multiProcessorCount);
  s->smem_per_block = static_cast<int>(std::max(prop.sharedMemPerBlockOptin, prop.sharedMemPerBlock));
  s->name = prop.name;
  s->fold_done = make_event(cudaEventDisableTiming);
  check(cudaFree(nullptr), "cudaFree (creating the context)");
  s->setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  DeviceState* raw = s.release();  // lives as long as the process
  states->emplace(device, raw);
  return *raw;
}

}  // namespace backends::cuda
SENS_END_NAMESPACE
