// sens backend `cuda`: the kernels of a model, compiled at run time by NVRTC from the model's own
// header (Dynamics::device_source(), included as "sens_model.hpp"; using SensModel =
// Dynamics::device_type_name()) and the engine's headers embedded at build time (embedded.hpp),
// with --std=c++17 --fmad=false --gpu-architecture=sm_<arch>, no fast-math.
//
// The cubin is cached on disk under $SENS_CACHE_DIR/cuda, else $XDG_CACHE_HOME/sens/cuda, else
// ~/.cache/sens/cuda, named by a 64-bit FNV-1a hash of the NVRTC version, the options, the
// generated source and every header text, so that changing any of them changes the name. A cache
// entry is written to a unique temporary file in that folder and renamed into place once it is
// completely written; a cache that cannot be read or written is skipped (and said so).
#pragma once

#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/integrator/options.hpp>
#include <string>

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

// Throws Error(unsupported) unless the model's extended width n + m is one the kernels take, 1 to
// SENS_MAX_WIDTH: one thread takes a whole step on Dual<w> / HyperDual<w> with its stages in
// registers and local memory, the controls travel in StepArgs, and the fold kernels stage their
// maps in the 48 KB of static shared memory (docs/gpu.md, "Width").
void check_width(const Dynamics& d);

// Which module: the per-step kernels of the heterogeneous algorithm (step_maps.cuh), or one of the
// two batch kernels (batch.cuh): a group of threads per trajectory, or one thread.
enum class Kernels { step_maps, batch_group, batch_thread };

// The generated NVRTC source of the kernels for a model, order and integration method (the model
// header and the kernels are included from it; SENS_CUDA_METHOD selects the tableau, so a module
// of one method has another source, cache name and in-memory key than one of the other). Throws
// Error(unsupported) for a model without device source or with more parameters than the kernels
// take.
[[nodiscard]] std::string generate_source(const Dynamics& d, int order, Kernels kernels = Kernels::step_maps,
                                          Method method = Method::rk87);

struct Compiled {
  std::string cubin;
  std::string log;          // the compiler's (ptxas resource usage when verbose)
  std::string key;          // the cache name
  bool from_cache = false;  // read from the disk cache instead of compiled
  std::string cache_note;   // why the cache was not written, if it was not
};

// Compiles the kernels of a model for sm_<arch>, or reads them from the disk cache when
// read_cache (never when verbose: a verbose compile is wanted for its log, and is not cached
// either). read_cache = false recompiles and rewrites an entry that could not be loaded. Throws
// Error(device) with the whole compiler log and the generated source when NVRTC fails.
[[nodiscard]] Compiled compile(const Dynamics& d, int order, int arch, bool verbose, bool read_cache = true,
                               Kernels kernels = Kernels::step_maps, Method method = Method::rk87);

}  // namespace backends::cuda
SENS_END_NAMESPACE
