// sens backend `cuda`: what the backend keeps per device for the life of the process -- the
// loaded modules (one per model source, order and width), the stream slots with their buffers,
// the timing events of the launches, the running product of the folds -- created on first use.
// It is never destroyed, so no CUDA call runs during static destruction; one propagation at a
// time uses a device (its mutex). Buffers grow and are reused by later propagations.
#pragma once

#include <cuda_runtime_api.h>

#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/integrator/options.hpp>
#include <string>
#include <vector>

#include "buffers.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

// The kernels of one model, order, width and integration method (step_maps.cuh), loaded on the
// device.
struct Module {
  cudaLibrary_t library = nullptr;  // never unloaded
  cudaKernel_t step = nullptr, reduce = nullptr, chunks = nullptr, fold = nullptr;
  double compile_seconds = 0.0;
  bool from_cache = false;
  std::string cache_note;  // why the disk cache was not written, if it was not
};

// The batch kernel of one model, order and integration method (batch.cuh), loaded on the device.
struct BatchModule {
  cudaLibrary_t library = nullptr;  // never unloaded
  cudaKernel_t kernel = nullptr;    // sens_batch_group (a group of threads per trajectory) or sens_batch
  double compile_seconds = 0.0;
  bool from_cache = false;
  std::string cache_note;
};

// One chunk of a batch in flight: its rows and results in pinned host memory and on the device,
// the work counter, the stream, and events around the kernel.
struct BatchSlot {
  Stream stream;
  Event start, after_kernel, done;
  PinnedBuffer h_rows, h_options, h_out, h_stats;
  DeviceBuffer d_rows, d_options, d_out, d_stats, d_next;
  long long first = 0, count = 0;  // the chunk's rows in the batch; count 0: none in flight
};

// The timing events of one sub-trajectory's launch (read after the integration).
struct LaunchEvents {
  Event start, after_step, after_chunks, stop;
};

// One stream's worth of a sub-trajectory in flight: its records (pinned, then on the device),
// its per-step maps, two reduction levels, and the tree's map back on the host.
struct Slot {
  Stream stream;
  Event copied;  // the records are on the device: h_rec may be refilled
  PinnedBuffer h_rec, h_out;
  DeviceBuffer d_rec, d_maps, d_a, d_b;
  long sub = -1;  // sub-trajectory index in flight, -1 if none
};

class DeviceState {
 public:
  int index = 0;
  int arch = 0;                   // compute capability, e.g. 90
  int sms = 1;                    // streaming multiprocessors
  int smem_per_block = 48 << 10;  // the most dynamic shared memory a block may ask for (opt-in)
  double setup_seconds = 0.0;     // the runtime's start and the context's creation, once per process
  std::string name;
  std::mutex mutex;  // one propagation at a time per device
  DeviceBuffer acc;  // running product of the folds (D form)
  Event fold_done;   // orders the folds of consecutive sub-trajectories

  // The kernels of a model for this device, compiled (or read from the disk cache) on first use.
  // A cached cubin that does not load is compiled again and rewritten.
  const Module& module(const Dynamics& d, int order, Method method = Method::rk87);
  // The batch kernel of a model for this device, compiled (or read from the disk cache) on first use.
  // group: sens_batch_group's module, else sens_batch's.
  const BatchModule& batch_module(const Dynamics& d, int order, Method method, bool group);
  // Batch slot k (stream and events created on first use); references stay valid.
  BatchSlot& batch_slot(int k);
  // The events of launch k of a propagation (reused by the next one); references stay valid.
  LaunchEvents& launch_events(std::size_t k);
  // Slot k, with its stream and event (created on first use); references stay valid.
  Slot& slot(int k);

 private:
  std::map<std::string, Module> m_modules;
  std::deque<LaunchEvents> m_events;
  std::deque<Slot> m_slots;
  std::map<std::string, BatchModule> m_batch_modules;
  std::deque<BatchSlot> m_batch_slots;
};

// The state of device `device`, made current on first use. Throws Error(device) naming what is
// missing when no device or driver is usable.
DeviceState& device_state(int device);

}  // namespace backends::cuda
SENS_END_NAMESPACE
