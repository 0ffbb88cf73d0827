// sens backend `parallel`: the CPU-thread executor of the stepwise driver (stepwise_driver.hpp).
//
// Each handed-off sub-trajectory is one job on the worker pool. A worker computes its per-step
// maps (StepWork) and reduces them as option reduce says:
//   chunked / sequential: the chunk maps (or the per-step maps) go to the fold, which the worker
//     that finds the next sub-trajectory in time order ready does -- it folds that one and any that
//     follow into the running product, one worker at a time, while the others go on computing;
//   tree: the worker reduces its maps itself with a binary-counter tree; sub-trajectory maps are
//     gathered in groups of 64 consecutive ones, which the worker that completes a group reduces
//     and pushes, in time order, into a tree over the groups (O(log) storage).
//
// Memory is bounded by the sub-trajectories in flight (handed off and not yet folded in, or not
// yet reduced with the tree): submit() waits while 4 per worker are, so a slow worker slows the
// integration down instead of letting the records pile up. Record buffers are recycled.
//
// A failure stops everything at once: a worker that throws keeps the first error, every queued
// job is skipped, running ones stop at their next step or chunk, failed() tells the driver to stop
// integrating, and abandon() (a failed or cancelled integration) does the same from the driver.
// Jobs hold the pipeline by shared_ptr, and finish() / abandon() return only once no job runs, so
// the model and controls it points to outlive every use.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <sens/backends/stepwise_driver.hpp>
#include <sens/backends/stepwise_host.hpp>
#include <string>
#include <vector>

#include "step_work.hpp"
#include "thread_pool.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::parallel {

struct PipelineConfig {
  int n = 0;  // state dimension
  int w = 0;  // state + controls
  int order = 1;
  int workers = 1;
  int threads = 2;  // workers + the integrating one (for the diagnostics)
  stepwise::DriverOptions options;
};

class Pipeline final : public stepwise::StepExecutor, public std::enable_shared_from_this<Pipeline> {
 public:
  // Sub-trajectories in flight per worker before submit() waits.
  static constexpr long in_flight_per_worker = 4;
  // Sub-trajectory maps per group of reduce=tree.
  static constexpr long group_size = 64;

  Pipeline(ThreadPool& pool, std::unique_ptr<StepWork> work, const PipelineConfig& config);

  double* records(long capacity) override;
  void submit(long count) override;
  [[nodiscard]] bool failed() const noexcept override;
  std::vector<double> finish() override;
  std::exception_ptr abandon() noexcept override;
  [[nodiscard]] std::string describe(const stepwise::DriverTimes& times) const override;

 private:
  struct Task {
    long index;
    std::vector<double> records;
    long count;
  };

  void run_one();
  void fold_ready(std::unique_lock<std::mutex>& lock);
  void add_tree_map(std::unique_lock<std::mutex>& lock, long index, std::vector<double> map);
  void retire_one();
  void cancel_locked();
  void recycle(std::vector<double>&& buffer);

  ThreadPool& m_pool;
  std::unique_ptr<StepWork> m_work;
  PipelineConfig m_cfg;
  bool m_tree;
  int m_chunk;  // chunk length of the worker's first level (0: none, the per-step maps)
  long m_max_in_flight;

  std::vector<double> m_current;  // the buffer being recorded (the driver's thread only)

  mutable std::mutex m_mutex;
  std::condition_variable m_done;  // jobs finished, folds advanced, failure
  std::condition_variable m_room;  // a sub-trajectory retired, or failure
  std::deque<Task> m_tasks;
  std::vector<std::vector<double>> m_free;  // record buffers to reuse
  long m_submitted = 0, m_retired = 0, m_outstanding = 0, m_peak = 0;
  std::atomic<bool> m_cancel{false};
  std::exception_ptr m_error;

  // chunked / sequential: the running product (D form) and the maps waiting for their turn.
  std::vector<double> m_acc, m_fold_tmp;
  std::map<long, std::vector<double>> m_pending;
  long m_next_fold = 0;
  bool m_folding = false;

  // tree: finished sub-trajectory maps not yet grouped, their count per group, reduced groups
  // not yet in time order, and the tree over the groups pushed so far.
  std::map<long, std::vector<double>> m_sub_maps;
  std::map<long, long> m_group_count;
  std::map<long, std::vector<double>> m_group_maps;
  long m_next_group = 0;
  stepwise::TreeReducer m_groups;
};

}  // namespace backends::parallel
SENS_END_NAMESPACE
