// sens backend `cuda`: the GPU paper's heterogeneous CPU + GPU algorithm (Arora, Russell, Vuduc).
//
// The stepwise driver (sens/backends/stepwise_driver.hpp, shared with `parallel`) integrates the
// state alone on the calling thread with adaptive RK8(7)13M, writing the mesh (t_j, h_j, x_j)
// straight into pinned host buffers of `nsub` steps (`tail_nsub` near the end); this backend's
// executor (src/executor.hpp) copies each full sub-trajectory to the GPU on its own stream, where
// it is processed while the CPU integrates the next one: one thread per step re-takes the step on
// dual / hyper-dual numbers from (I, 0) (the variational equations of that one step,
// stepwise.hpp). The maps are then reduced with the chain rule (the paper's Eq. 4, 5;
// sens/sensitivity/compose.hpp) in one of three ways (option reduce):
//   chunked (default): one block per chunk of `chunk` steps folds them in time order, then one
//     block folds the chunk maps in time order into a running product that crosses
//     sub-trajectories (ordered by events); the same arithmetic as `parallel`, bit for bit;
//   sequential: one block folds every per-step map in time order (slow tail);
//   tree: the paper's balanced in-block tree, level after level down to one map per
//     sub-trajectory, which comes back to the host and is composed there (three orders of
//     magnitude less accurate on long eccentric orbits: docs/gpu.md, "Accuracy").
//
// The kernels are compiled at run time by NVRTC from the model's own header
// (Dynamics::device_source()) with the engine's scalar and integrator headers, IEEE double,
// --fmad=false, for the device's architecture; the module is cached on disk ($SENS_CACHE_DIR, else
// $XDG_CACHE_HOME/sens/cuda, else ~/.cache/sens/cuda) keyed by a hash of the sources and options,
// and in memory for the life of the process. So any model plugin pairs with `cuda` at run time.
// The kernels take state plus controls up to SENS_MAX_WIDTH (8); a wider model is refused with
// Error(unsupported) (`parallel` takes any width).
//
// Options: nsub (steps per sub-trajectory; default 30720/scale, scale 4 for order 1 and 2 for
// order 2, as in the paper; a multiple of 16), tail_nsub, block (threads per block, 256), streams
// (3), reduce (chunked | sequential | tree), chunk (16), device (CUDA device index, 0).
//
// This header exposes no CUDA type; only the files of src/ include the CUDA runtime and NVRTC
// (src/cuda.cpp lists them).
#pragma once

#include <memory>
#include <sens/backend.hpp>
#include <sens/integrator/options.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends {

namespace cuda {

inline constexpr const char* name = "cuda";
inline constexpr const char* description =
    "the GPU paper's heterogeneous algorithm: state on the CPU, per-step STM/STT maps and their reduction on the GPU "
    "(NVRTC kernels from the model's source, IEEE double)";
[[nodiscard]] std::unique_ptr<SensitivityBackend> create();

// True when a CUDA device and driver are usable; otherwise false and *why says what is missing.
bool device_available(std::string* why = nullptr, int device = 0);

// The per-step maps of `count` recorded steps of the integration method `method` computed on the
// GPU (the tests' CPU/GPU diff): records are (t_j, h_j, x_j[0..n)) back to back; returns count *
// map_size(n + m, order) doubles and, when x_next != nullptr, the value parts of the steps
// (count * n).
std::vector<double> device_step_maps(const Dynamics& dynamics, int order, const std::vector<double>& records,
                                     const std::vector<double>& u, const std::vector<double>& params, int device = 0,
                                     std::vector<double>* x_next = nullptr, Method method = Method::rk87);

// The NVRTC source of the kernels for a model, as compiled (for the notes and for debugging).
std::string kernel_source(const Dynamics& dynamics, int order, Method method = Method::rk87);

// Compiles the kernels for a model with NVRTC for the given architecture (e.g. 90) without any
// device, returning the cubin size; throws Error(device) with the compiler log on failure. The
// log (ptxas resource usage when verbose) goes to *log.
long compile_only(const Dynamics& dynamics, int order, int arch, std::string* log = nullptr, bool verbose = false,
                  Method method = Method::rk87);

// The same for the batch kernels (run_batch; kernels/batch.cuh): the group kernel (the default, a
// group of threads per trajectory) and its generated source, and the thread kernel (one thread per
// trajectory).
long compile_batch_only(const Dynamics& dynamics, int order, int arch, std::string* log = nullptr, bool verbose = false,
                        Method method = Method::rk87);
long compile_thread_batch_only(const Dynamics& dynamics, int order, int arch, std::string* log = nullptr,
                               bool verbose = false, Method method = Method::rk87);
std::string batch_kernel_source(const Dynamics& dynamics, int order, Method method = Method::rk87);

}  // namespace cuda

}  // namespace backends
SENS_END_NAMESPACE
