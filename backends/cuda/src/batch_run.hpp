// sens backend `cuda`: the GPU batch on the device (run_batch): the persistent kernel of
// kernels/batch.cuh over chunks of rows streamed through device memory, two chunks in flight on
// two streams, the results of one assembled on the host while the next runs.
#pragma once

#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <span>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

// The batch kernels (kernels/batch.cuh): a group of threads per trajectory, or one thread.
enum class BatchKernel { group, thread };

struct BatchConfig {
  int device = 0;
  BatchKernel kernel = BatchKernel::group;
  int block = 128;        // threads per block (multiple of 32)
  int blocks_per_sm = 0;  // resident blocks per SM; 0: as many as the kernel's resources allow
  long long chunk = 0;    // rows per chunk; 0: batch::chunk_rows's choice
};

// Propagates every row (checked, resolved, eligible: batch::ineligible is empty) on the device
// and fills `results` in row order; the first result's diagnostics describe the run. Throws
// Error(device) for a CUDA failure, after waiting for every copy in flight.
void run_batch_on_device(const Dynamics& d, std::span<const Problem> rows, const BatchConfig& cfg,
                         std::vector<Result>& results);

}  // namespace backends::cuda
SENS_END_NAMESPACE
