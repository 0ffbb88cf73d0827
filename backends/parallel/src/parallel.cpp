// sens backend `parallel`: the options, and the propagation as the stepwise driver
// (stepwise_driver.hpp) with the CPU-thread executor (pipeline.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <sens/backends/parallel.hpp>
#include <sens/backends/stepwise_driver.hpp>
#include <string>
#include <thread>
#include <vector>

#include "pipeline.hpp"
#include "step_work.hpp"
#include "thread_pool.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::parallel {

namespace {

std::vector<OptionSpec> parallel_options() {
  return {
      {"nsub", "128", "steps per sub-trajectory handed to a worker (>= 1)"},
      {"reduce", "chunked",
       "chunked: each worker folds every chunk of `chunk` steps of its sub-trajectory in time order, then the chunk "
       "maps are folded in time order by one worker at a time (as accurate as sequential, docs/gpu.md); sequential: "
       "every per-step map folded in time order by one worker at a time (the fold is serial); tree: balanced trees "
       "within and across sub-trajectories (parallel, ~1e-8 after 100 revolutions)"},
      {"chunk", "16", "steps per chunk of reduce=chunked (>= 1); chunks start at each sub-trajectory's first step"},
      {"tail_nsub", "16",
       "steps per sub-trajectory once the rest of the trajectory (estimated from the mean step so far) would fit in "
       "one sub-trajectory per worker (0: off), so that the work left when the state integration ends is one short "
       "hand-off"},
      {"threads", "0", "threads in all, the integrating one included (0: the hardware threads; >= 2 uses workers)"}};
}

class Backend final : public SensitivityBackend {
 public:
  Backend() : SensitivityBackend({parallel::name, parallel::description, {1, 2}, true, parallel_options()}) {}
  Result run(const Dynamics& d, const Problem& p) const override;

 private:
  mutable Pools m_pools;  // the worker threads, by worker count
};

Result Backend::run(const Dynamics& d, const Problem& p) const {
  const OptionValues opts(*this, p.options);
  PipelineConfig cfg;
  cfg.options = stepwise::parse_driver_options(opts, parallel::name, {});
  long threads = opts.integer("threads", 0, 4096);
  if (threads == 0) threads = std::max(2u, std::thread::hardware_concurrency());
  cfg.workers = static_cast<int>(std::max(1L, threads - 1));
  cfg.threads = cfg.workers + 1;
  cfg.n = d.state_dim();
  cfg.w = d.state_dim() + d.control_dim();
  cfg.order = p.order;
  auto pipe = std::make_shared<Pipeline>(
      m_pools.get(cfg.workers), make_step_work(d, p.u.data(), p.params.data(), p.order, p.integrator.method), cfg);
  // Near the end hand off every tail_nsub steps, once the rest would fit in one sub-trajectory per
  // worker; at multiples of the current length, so that with the defaults (128, 16) every chunk
  // of 16 starts at a multiple of 16, as in `cuda`.
  const stepwise::HandOffRule rule{cfg.options.nsub, cfg.options.tail_nsub,
                                   static_cast<double>(cfg.options.nsub) * cfg.workers, 0};
  return stepwise::propagate_stepwise(parallel::name, d, p, rule, *pipe);
}

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace backends::parallel
SENS_END_NAMESPACE
