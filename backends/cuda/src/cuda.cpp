// sens backend `cuda`: the options, and the propagation as the stepwise driver
// (stepwise_driver.hpp) with the CUDA-streams executor (executor.hpp).
//
// The files of this backend, one concern each (only they include the CUDA runtime and NVRTC):
//   cuda_error.hpp     CUDA / NVRTC statuses as Error(device) naming the call
//   buffers.hpp        device and pinned host buffers, streams and events as owning types
//   nvrtc_compile.hpp  the generated kernel source, NVRTC, the on-disk module cache
//   device_state.hpp   per device: modules, stream slots, events (process-wide)
//   launch.hpp         the kernel launches of one sub-trajectory
//   executor.hpp       the executor of the stepwise driver
//   batch_run.hpp      the GPU batch on the device (run_batch); batch_host.cpp its host side
//                      (sens/backends/cuda_batch.hpp: eligibility, chunks, rows, results)
//   cuda.cpp           the backend (this file); test_hooks.cpp the functions the tests call
//   ../kernels/        step_maps.cuh (the kernels) and step_args.hpp (their argument block);
//                      batch.cuh and batch_kernel.hpp (the batch kernel, its worker and layout)
// The CUDA runtime is linked statically (cudart_static) and loads the driver lazily, so the
// plugin loads on a machine without a GPU or driver and propagate() says so with an
// Error(device); libcuda is never linked directly.
#include <fmt/format.h>

#include <memory>
#include <mutex>
#include <sens/backends/cuda.hpp>
#include <sens/backends/cuda_batch.hpp>
#include <sens/backends/stepwise_driver.hpp>
#include <span>
#include <string>
#include <vector>

#include "batch_run.hpp"
#include "cuda_error.hpp"
#include "device_state.hpp"
#include "executor.hpp"
#include "nvrtc_compile.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

namespace {

std::vector<OptionSpec> cuda_options() {
  return {{"nsub", "0",
           "steps per sub-trajectory (multiple of 16; 0: the seed's 30720/scale, 7680 for order 1, 15360 for order 2)"},
          {"block", "256",
           "threads per block of the step-map kernel (at most: fewer when a sub-trajectory has fewer than block x SMs "
           "steps, so "
           "that it spreads over every SM) and of the tree reduction (multiple of 32, <= 1024)"},
          {"streams", "3", "CUDA streams, i.e. sub-trajectories in flight (>= 1)"},
          {"tail_nsub", "1024",
           "steps per sub-trajectory once the rest of the trajectory would fit in one of nsub steps (a multiple of 16; "
           "0: off), "
           "so that little GPU work is left when the state integration ends"},
          {"reduce", "chunked",
           "chunked: each chunk of `chunk` steps folded in time order by one GPU block, then the chunk maps folded in "
           "time order "
           "(as accurate as sequential, docs/gpu.md); sequential: every per-step map folded in time order by one block "
           "(slow tail); "
           "tree: the seed's balanced in-block tree, then across blocks and sub-trajectories (~1e-9 after 100 "
           "revolutions)"},
          {"chunk", "16", "steps per chunk of reduce=chunked (>= 1)"},
          {"device", "0", "CUDA device index"},
          {"batch", "gpu",
           "propagate_batch: gpu = one whole trajectory per GPU thread (orders 1 and 2; rows with times, wrt or "
           "record_mesh go to the CPU path); cpu = each row through this backend's propagation on CPU threads"},
          {"batch_kernel", "group",
           "the GPU batch kernel: group = a group of threads per trajectory (8 at order 1, 32 at order 2), its "
           "workspace in shared memory; thread = one thread per trajectory, its workspace in local memory (the same "
           "bits)"},
          {"batch_block", "0",
           "threads per block of the batch kernel (a multiple of 32, <= 1024; 0: one warp for the group kernel, so "
           "that shared memory holds the most trajectories per SM, 128 for the thread kernel)"},
          {"batch_blocks_per_sm", "0",
           "resident blocks per SM of the persistent batch kernel (0: as many as its registers allow)"},
          {"batch_chunk", "0",
           "rows per chunk streamed through device memory (0: 16 resident threads' worth, at most 256 MiB of rows "
           "and results)"}};
}

class Backend final : public SensitivityBackend {
 public:
  Backend() : SensitivityBackend({cuda::name, cuda::description, {1, 2}, true, cuda_options()}) {}
  void prepare(const Dynamics& d, const Problem& p) const override;
  Result run(const Dynamics& d, const Problem& p) const override;
  bool run_batch(const Dynamics& d, std::span<const Problem> rows, std::vector<Result>& results) const override;
};

// The GPU batch: when the rows are of a kind it takes (batch::ineligible) and a device
// is there; otherwise false, and propagate_batch runs each row through run() on CPU threads (which
// also reports what the GPU batch does not check itself, e.g. a missing device or bad integrator
// options, with run()'s own messages).
bool Backend::run_batch(const Dynamics& d, std::span<const Problem> rows, std::vector<Result>& results) const {
  if (!batch::ineligible(d, rows).empty()) return false;
  const OptionValues opts(*this, rows.front().options);
  if (opts.choice("batch", {"gpu", "cpu"}) == "cpu") return false;
  BatchConfig cfg;
  cfg.device = static_cast<int>(opts.integer("device", 0, 1023));
  cfg.kernel = opts.choice("batch_kernel", {"group", "thread"}) == "group" ? BatchKernel::group : BatchKernel::thread;
  cfg.block = static_cast<int>(opts.integer("batch_block", 0, 1024));
  if (cfg.block == 0) cfg.block = cfg.kernel == BatchKernel::group ? 32 : 128;
  if (cfg.block % 32 != 0)
    throw Error(
        ErrorKind::invalid_input,
        fmt::format("backend 'cuda': option batch_block must be a multiple of 32, but {} was given", cfg.block));
  cfg.blocks_per_sm = static_cast<int>(opts.integer("batch_blocks_per_sm", 0, 64));
  cfg.chunk = opts.integer("batch_chunk", 0, 1L << 40);
  if (!device_available(nullptr, cfg.device)) return false;
  run_batch_on_device(d, rows, cfg, results);
  return true;
}

// The options of a propagation.
CudaConfig config_of(const OptionValues& opts, const Problem& p) {
  CudaConfig cfg;
  // nsub and tail_nsub multiples of 16, and hand-offs at multiples of 16: the chunks of 16 steps
  // are those of `parallel`, and so are the bits.
  cfg.options = stepwise::parse_driver_options(opts, cuda::name, {1L << 26, 16, 30720 / (p.order == 1 ? 4 : 2)});
  cfg.block = static_cast<int>(opts.integer("block", 32, 1024));
  if (cfg.block % 32 != 0)
    throw Error(ErrorKind::invalid_input,
                fmt::format("backend 'cuda': option block must be a multiple of 32, but {} was given", cfg.block));
  cfg.streams = static_cast<int>(opts.integer("streams", 1, 32));
  cfg.device = static_cast<int>(opts.integer("device", 0, 1023));
  return cfg;
}

// The device's context (created once per process, DeviceState), the model's per-step module
// (compiled once, or read from the disk cache) and the buffers, before the clock of Result::seconds
// starts: a first call in a process costs the context's creation (0.12 s on an H200) and, for a
// model never compiled on this machine, NVRTC's compile; the propagation's `seconds` is its own.
// Without a device it does nothing and run() says what is missing.
void Backend::prepare(const Dynamics& d, const Problem& p) const {
  const OptionValues opts(*this, p.options);
  const int device = static_cast<int>(opts.integer("device", 0, 1023));
  if (p.order < 1 || !device_available(nullptr, device)) return;
  check_width(d);
  const CudaConfig cfg = config_of(opts, p);
  DeviceState& ds = device_state(device);
  const std::lock_guard<std::mutex> lock(ds.mutex);
  check(cudaSetDevice(device), "cudaSetDevice");
  const Module& mod = ds.module(d, p.order, p.integrator.method);
  // The module's kernels loaded (the runtime loads them lazily, at their first launch) and the
  // stream slots' buffers sized for this problem, as the propagation's executor will want them.
  for (const cudaKernel_t k : {mod.step, mod.reduce, mod.chunks, mod.fold}) {
    cudaFuncAttributes attr{};
    check(cudaFuncGetAttributes(&attr, reinterpret_cast<const void*>(k)), "cudaFuncGetAttributes");
  }
  const CudaExecutor sized(ds, mod, d, p, cfg);
  check(cudaDeviceSynchronize(), "cudaDeviceSynchronize");
}

Result Backend::run(const Dynamics& d, const Problem& p) const {
  const OptionValues opts(*this, p.options);
  const CudaConfig cfg = config_of(opts, p);
  check_width(d);

  DeviceState& ds = device_state(cfg.device);
  std::lock_guard<std::mutex> lock(ds.mutex);
  check(cudaSetDevice(cfg.device), "cudaSetDevice");
  const Module& mod = ds.module(d, p.order, p.integrator.method);
  CudaExecutor executor(ds, mod, d, p, cfg);
  // The tail once the rest would fit in one sub-trajectory: then what is left for the GPU when
  // the integration ends is one short sub-trajectory's latency, not up to nsub steps' worth.
  const stepwise::HandOffRule rule{cfg.options.nsub, cfg.options.tail_nsub, static_cast<double>(cfg.options.nsub), 16};
  return stepwise::propagate_stepwise(cuda::name, d, p, rule, executor);
}

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace backends::cuda
SENS_END_NAMESPACE
