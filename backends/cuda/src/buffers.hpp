// sens backend `cuda`: owners of CUDA resources. Device and pinned host buffers that grow on
// demand, streams and events; each frees what it holds when it goes away (its destructor cannot
// throw, so a failing free there is ignored: the context is being torn down anyway), and is
// movable, not copyable. Growing a buffer frees the old allocation first, checked.
#pragma once

#include <cuda_runtime_api.h>

#include <cstddef>
#include <sens/config.hpp>
#include <utility>

#include "cuda_error.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

struct DeviceMemory {
  static constexpr bool pinned = false;
  static constexpr const char* release_name = "cudaFree";
  static cudaError_t allocate(void** p, std::size_t bytes) { return cudaMalloc(p, bytes); }
  static cudaError_t release(void* p) { return cudaFree(p); }
};
struct PinnedMemory {
  static constexpr bool pinned = true;
  static constexpr const char* release_name = "cudaFreeHost";
  static cudaError_t allocate(void** p, std::size_t bytes) { return cudaHostAlloc(p, bytes, cudaHostAllocDefault); }
  static cudaError_t release(void* p) { return cudaFreeHost(p); }
};

// An allocation of doubles in Memory (device or pinned host), empty until ensure() is called.
template <class Memory>
class Buffer {
 public:
  Buffer() = default;
  ~Buffer() {
    if (m_ptr != nullptr) (void)Memory::release(m_ptr);
  }
  Buffer(Buffer&& o) noexcept : m_ptr(std::exchange(o.m_ptr, nullptr)), m_bytes(std::exchange(o.m_bytes, 0)) {}
  Buffer& operator=(Buffer&& o) noexcept {
    if (this != &o) {
      Buffer old(std::move(*this));
      m_ptr = std::exchange(o.m_ptr, nullptr);
      m_bytes = std::exchange(o.m_bytes, 0);
    }
    return *this;
  }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  // At least `bytes` (for `what`, named by an out-of-memory Error); the contents are lost when
  // it has to grow.
  double* ensure(std::size_t bytes, const char* what) {
    if (bytes > m_bytes) {
      double* old = std::exchange(m_ptr, nullptr);
      m_bytes = 0;
      if (old != nullptr) check(Memory::release(old), Memory::release_name);
      void* p = nullptr;
      const cudaError_t e = Memory::allocate(&p, bytes);
      if (e != cudaSuccess) fail_allocation(e, Memory::pinned, bytes, what);
      m_ptr = static_cast<double*>(p);
      m_bytes = bytes;
    }
    return m_ptr;
  }
  [[nodiscard]] double* get() const { return m_ptr; }
  [[nodiscard]] std::size_t bytes() const { return m_bytes; }

 private:
  double* m_ptr = nullptr;
  std::size_t m_bytes = 0;
};

using DeviceBuffer = Buffer<DeviceMemory>;
using PinnedBuffer = Buffer<PinnedMemory>;

// A stream or an event, destroyed with it.
template <class H, cudaError_t (*Destroy)(H)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(H h) : m_h(h) {}
  ~Handle() {
    if (m_h != nullptr) (void)Destroy(m_h);
  }
  Handle(Handle&& o) noexcept : m_h(std::exchange(o.m_h, nullptr)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      Handle old(std::move(*this));
      m_h = std::exchange(o.m_h, nullptr);
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  [[nodiscard]] H get() const { return m_h; }

 private:
  H m_h = nullptr;
};

inline cudaError_t destroy_stream(cudaStream_t s) { return cudaStreamDestroy(s); }
inline cudaError_t destroy_event(cudaEvent_t e) { return cudaEventDestroy(e); }
using Stream = Handle<cudaStream_t, destroy_stream>;
using Event = Handle<cudaEvent_t, destroy_event>;

// A non-blocking stream; an event with the given flags (cudaEventDefault times, cudaEventDisableTiming does not).
inline Stream make_stream() {
  cudaStream_t s = nullptr;
  check(cudaStreamCreateWithFlags(&s, cudaStreamNonBlocking), "cudaStreamCreateWithFlags");
  return Stream(s);
}
inline Event make_event(unsigned flags) {
  cudaEvent_t e = nullptr;
  check(cudaEventCreateWithFlags(&e, flags), "cudaEventCreateWithFlags");
  return Event(e);
}

}  // namespace backends::cuda
SENS_END_NAMESPACE
