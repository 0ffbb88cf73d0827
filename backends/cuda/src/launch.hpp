// sens backend `cuda`: the launches of the kernels (step_maps.cuh) on a stream: the records of a
// sub-trajectory to the device, its per-step maps, and their reduction (option reduce).
#pragma once

#include <cuda_runtime_api.h>

#include <sens/backends/stepwise_driver.hpp>
#include <sens/config.hpp>
#include <vector>

#include "device_state.hpp"
#include "step_args.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

using cuda_kernels::StepArgs;

// The kernel arguments that do not change during a propagation: parameters and controls.
[[nodiscard]] StepArgs make_args(const std::vector<double>& u, const std::vector<double>& p);

// One sub-trajectory's launch.
struct SubLaunch {
  long count = 0;  // records in the slot's pinned buffer
  int n = 0;       // state dimension
  int ms = 0;      // doubles per map
  int block = 256;
  int sms = 1;
  stepwise::Reduce reduce = stepwise::Reduce::chunked;
  int chunk = 16;
  double* acc = nullptr;            // the running product of the folds
  cudaEvent_t fold_done = nullptr;  // the previous sub-trajectory's fold
};

// Launches, on s.stream, the copy of the records to the device (then event s.copied), the
// step-map kernel and the reduction: chunked = the chunk kernel, then the fold of the chunk maps
// into acc after the previous sub-trajectory's fold (event fold_done); sequential = the fold of
// the per-step maps; tree = the in-block tree levels and the copy of the one resulting map back
// to s.h_out. ev brackets the phases for the diagnostics.
void launch_sub(const Module& mod, Slot& s, const LaunchEvents& ev, StepArgs args, const SubLaunch& l);

// sens_step_maps over the `args.count` records at args.records, blocks of 128, on `stream` (the
// tests' CPU/GPU diff).
void launch_step_maps(const Module& mod, StepArgs args, cudaStream_t stream);

}  // namespace backends::cuda
SENS_END_NAMESPACE
