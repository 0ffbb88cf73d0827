// sens backend `cuda`: the CUDA-streams executor of the stepwise driver (stepwise_driver.hpp).
//
// The driver writes the records (t_j, h_j, x_j) straight into the pinned host buffer of the
// current stream slot; submit() launches the slot on its stream (launch.hpp: the copy of the
// records, the step-map kernel, the reduction) and moves on to the next slot, first waiting until
// that slot's previous records are on the device (with a fold nothing else is read back, and later
// launches on its stream queue behind its kernels; the tree also waits for its map). finish()
// drains the slots, reads the events' timings, and returns the running product of the folds (or
// the tree of the sub-trajectory maps, composed on the host). abandon() waits for every stream,
// so that no copy still reads a pinned buffer that the next propagation refills.
#pragma once

#include <exception>
#include <sens/backends/stepwise_driver.hpp>
#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <string>
#include <vector>

#include "device_state.hpp"
#include "launch.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

struct CudaConfig {
  stepwise::DriverOptions options;
  int block = 256;
  int streams = 3;
  int device = 0;
};

class CudaExecutor final : public stepwise::StepExecutor {
 public:
  // Sizes the slots' buffers for the problem and resets the running product; the caller holds
  // ds.mutex for the executor's life and has made the device current.
  CudaExecutor(DeviceState& ds, const Module& mod, const Dynamics& d, const Problem& p, const CudaConfig& cfg);

  double* records(long capacity) override;
  void submit(long count) override;
  [[nodiscard]] bool failed() const noexcept override { return false; }  // errors are thrown
  std::vector<double> finish() override;
  std::exception_ptr abandon() noexcept override;
  [[nodiscard]] std::string describe(const stepwise::DriverTimes& times) const override;

 private:
  void harvest(Slot& s);

  DeviceState& m_ds;
  const Module& m_mod;
  CudaConfig m_cfg;
  int m_w, m_order;
  SubLaunch m_launch;  // count set per sub-trajectory
  StepArgs m_args;
  bool m_folds;
  int m_cur = 0;
  long m_subs = 0;
  std::vector<std::vector<double>> m_sub_maps;  // reduce=tree: one map per sub-trajectory
  // Event-timed GPU phases summed over sub-trajectories (the fold's includes its wait for the
  // previous fold).
  double m_gpu_ms = 0.0, m_step_ms = 0.0, m_chunk_ms = 0.0, m_fold_ms = 0.0;
};

}  // namespace backends::cuda
SENS_END_NAMESPACE
