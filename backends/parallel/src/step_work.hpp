// sens backend `parallel`: the arithmetic a worker does with one sub-trajectory, at the width
// w = n + m of the propagation. Up to SENS_MAX_WIDTH, w is a compile-time constant W: step maps
// on Dual<W> / HyperDual<W> with the scratch on the stack (stepwise::step_map_cpu<W>), products
// with sens::compose_map_fixed<W>, which vectorises. Above it, the run-time-width path: each step
// taken in blocks of SENS_MAX_WIDTH derivative directions (first order) or pairs of half-blocks
// (second order) on Dual<8> / HyperDual<8> with heap scratch (stepwise::RuntimeWidthStepMap, one
// per call), products with the generic sens::compose_map. Both products give the bits of the
// GPU's entry functions (tests: Stepwise.FixedWidthComposeIsComposeMapBitForBit), and a blocked
// step the bits of one wide evaluation (ParallelWide.*).
#pragma once

#include <atomic>
#include <memory>
#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/integrator/options.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::parallel {

// Records are n + 2 doubles per step: t_j, h_j, x_j[0..n) (stepwise_driver.hpp). The functions
// are const and keep their scratch per call, so any number of workers share one object. Those
// that take `stop` return false, their output unspecified, when it was set before they were done.
class StepWork {
 public:
  virtual ~StepWork() = default;

  // chunk <= 1: the per-step maps of the records [0, count), back to back. chunk >= 2: the maps
  // of its chunks of `chunk` consecutive steps (the last one shorter), each folded in time order
  // from the chunk's first step (the arithmetic of sens::fold_range and of the GPU's
  // sens_chunks); each step's map goes straight into its chunk's product, never stored.
  virtual bool chunk_maps(const double* records, long count, int chunk, std::vector<double>& out,
                          const std::atomic<bool>& stop) const = 0;
  // The balanced-tree product of the per-step maps of the records (reduce=tree).
  virtual bool tree_map(const double* records, long count, std::vector<double>& out,
                        const std::atomic<bool>& stop) const = 0;
  // acc = maps[count - 1] o ... o maps[0] o acc, one product at a time, in time order; tmp is
  // scratch of acc's size.
  virtual void fold(std::vector<double>& acc, std::vector<double>& tmp, const double* maps, long count) const = 0;
};

// The arithmetic for the model's width n + m (any width >= 1) and the propagation's method; u and
// p must outlive it.
[[nodiscard]] std::unique_ptr<StepWork> make_step_work(const Dynamics& d, const double* u, const double* p, int order,
                                                       Method method = Method::rk87);

}  // namespace backends::parallel
SENS_END_NAMESPACE
