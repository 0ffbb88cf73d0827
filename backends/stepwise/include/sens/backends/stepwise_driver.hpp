// sens: the driver of the GPU paper's heterogeneous algorithm (Arora, Russell, Vuduc), shared by
// the backends `parallel` (CPU threads) and `cuda` (CUDA streams). Host only.
//
// The driver owns what does not depend on where the per-step maps are computed:
//   * the state integration on the calling thread (integrate_adaptive<double>, step control on the
//     state alone, so the mesh is that of `variational` and `dual`), with an observer that writes
//     each accepted step's record (t_j, h_j, x_j) into the executor's buffer;
//   * the hand-off rule: a sub-trajectory of `nsub` records goes to the executor and the
//     integration goes on at once; near the end (the steps left, estimated from the mean step so
//     far, are fewer than the executor's horizon) sub-trajectories are `tail_nsub` long, so that
//     what is left to do when the integration ends is one short hand-off (HandOffRule);
//   * the mesh for Problem::record_mesh, progress and cancellation through Problem::monitor
//     (sens::monitored), failures: an integration that fails or is cancelled, or an executor
//     that fails, stops everything at once (queued work is skipped) and surfaces its error;
//   * the statistics, the hand-off and tail timings, and the Result (stepwise::extract_result).
// An executor (StepExecutor) does the rest: the per-step maps of each sub-trajectory and their
// chain-rule reduction (seed Eq. 4, 5), in the order the records are handed off.
//
// Records are n + 2 doubles per step, back to back: t_j, h_j, x_j[0..n).
#pragma once

#include <exception>
#include <sens/backend.hpp>
#include <sens/dynamics.hpp>
#include <sens/integrator/options.hpp>
#include <sens/problem.hpp>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace stepwise {

// How the per-step maps are reduced (option reduce; docs/gpu.md, "Accuracy").
enum class Reduce {
  chunked,     // chunks of `chunk` steps folded in time order, then the chunk maps folded in time order
  sequential,  // every per-step map folded in time order
  tree,        // the seed's balanced tree
};
[[nodiscard]] const char* reduce_name(Reduce r);

// The options both backends take (their defaults and descriptions are each backend's own).
struct DriverOptions {
  long nsub = 0;       // steps per sub-trajectory
  long tail_nsub = 0;  // steps per sub-trajectory near the end (0: off)
  Reduce reduce = Reduce::chunked;
  int chunk = 16;  // steps per chunk of reduce=chunked
};

// What a backend accepts for them.
struct OptionRules {
  long max = 100'000'000;  // the largest nsub and tail_nsub
  long multiple = 1;       // nsub and tail_nsub must be multiples of this
  long nsub_auto = 0;      // the nsub that `nsub=0` asks for (0: nsub must be >= 1)
};

// Parses nsub, tail_nsub, reduce and chunk; an Error names the backend, the option and the range.
[[nodiscard]] DriverOptions parse_driver_options(const OptionValues& opts, std::string_view backend,
                                                 const OptionRules& rules);

// When a sub-trajectory is handed off. With the defaults of both backends (nsub and tail_nsub
// multiples of 16, hand-offs at multiples of 16) every chunk of 16 steps starts at a multiple of
// 16 of the whole mesh, so `parallel` and `cuda` compose the same chunks and give the same bits.
struct HandOffRule {
  long nsub = 128;
  long tail_nsub = 0;
  double horizon = 0.0;  // the tail starts when fewer steps than this are estimated to be left
  long granule = 0;      // hand off at multiples of this many records (0: of the current limit)

  // True near the end: after `recorded` >= 1 steps from t0, the next step starts at t_next.
  [[nodiscard]] bool tail(double t0, double tf, double t_next, long recorded) const;
  // True when `filled` records are to be handed off now.
  [[nodiscard]] bool hand_off(long filled, bool in_tail) const {
    const long limit = in_tail ? tail_nsub : nsub;
    return filled >= limit && filled % (granule > 0 ? granule : limit) == 0;
  }
};

// What the driver measured, for the executor's diagnostics.
struct DriverTimes {
  double handoff_ms = 0.0;  // in submit() while the state was integrated (launches, waits)
  double tail_ms = 0.0;     // from the end of the state integration to the trajectory's map
  long sub_trajectories = 0;
};

// Where the per-step maps are computed and reduced. The driver calls, on its thread:
// records() for room, submit() once per sub-trajectory in time order, failed() after every
// step, then finish() when the integration succeeded, and abandon() when it failed, was
// cancelled or stopped because failed() said so, and after any call that threw (finish()
// included); describe() last, after a finish() that returned.
class StepExecutor {
 public:
  virtual ~StepExecutor() = default;
  StepExecutor() = default;
  StepExecutor(const StepExecutor&) = delete;
  StepExecutor& operator=(const StepExecutor&) = delete;

  // The buffer of the sub-trajectory being recorded, with room for `capacity` records; the
  // records already written into it (its first ones) are kept.
  [[nodiscard]] virtual double* records(long capacity) = 0;
  // Hands off the first `count` >= 1 records of the buffer: the next sub-trajectory in time
  // order. May wait for room (bounded memory); after it, records() gives a fresh buffer.
  virtual void submit(long count) = 0;
  // True once the work has failed (the error is abandon()'s): the integration stops.
  [[nodiscard]] virtual bool failed() const noexcept = 0;
  // After the last submit(): waits for the work and returns the map of the whole trajectory in
  // the extended variables (D form, sens::map_size(n + m, order) doubles).
  [[nodiscard]] virtual std::vector<double> finish() = 0;
  // Gives up: queued work is skipped, running work is waited for (or stops at its next check).
  // Returns the error the work failed with, if it did. Never throws.
  virtual std::exception_ptr abandon() noexcept = 0;
  // One line for Result::diagnostics.
  [[nodiscard]] virtual std::string describe(const DriverTimes& times) const = 0;
};

// Evaluations of the model's rhs in a derivative scalar per re-taken step: the method's stages (13
// for RK8(7)13M, 16 for Verner 9(8)) per block of derivative directions (sens/diff/seeds.hpp; one
// block up to SENS_MAX_WIDTH).
[[nodiscard]] long rhs_evaluations_per_step(int w, int order, Method method);

// The propagation of `problem` (order 1 or 2) with the per-step maps computed by `executor`.
// Throws Error(integration) / Error(cancelled) when the state integration fails or is stopped,
// the executor's own error when it fails, and whatever the model's rhs throws on the calling
// thread; in every case the executor has been abandoned first.
[[nodiscard]] Result propagate_stepwise(std::string_view backend, const Dynamics& dynamics, const Problem& problem,
                                        const HandOffRule& rule, StepExecutor& executor);

}  // namespace stepwise
SENS_END_NAMESPACE
