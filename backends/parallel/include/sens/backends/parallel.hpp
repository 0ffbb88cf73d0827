// sens backend `parallel`: the seed's heterogeneous algorithm (Arora, Russell, Vuduc) on CPU threads.
//
// The stepwise driver (sens/backends/stepwise_driver.hpp, shared with `cuda`) integrates the state
// alone on the calling thread with adaptive RK8(7)13M and hands the mesh (t_j, h_j, x_j) off in
// sub-trajectories of `nsub` steps (`tail_nsub` near the end); this backend's executor
// (src/pipeline.hpp) gives each to a pool of worker threads while the integration goes on: a
// worker re-takes each step from (x_j, h_j) on dual (order 1) or hyper-dual (order 2) numbers
// seeded with (I, 0) -- the variational equations of that one step, stepwise.hpp -- and the
// per-step maps are reduced with the chain rule (seed Eq. 4, 5), either (option reduce)
//   chunked (default): the worker folds each chunk of `chunk` consecutive steps in time order, and
//     the chunk maps are folded in time order into a running product by one worker at a time;
//   sequential: every per-step map folded in time order by one worker at a time, or
//   tree: each sub-trajectory's maps in a balanced tree; groups of 64 consecutive sub-trajectory
//     maps are reduced by the worker that completes the group, and the group maps in a tree over
//     the groups (fully parallel, but ~1e3 less accurate on long eccentric orbits: docs/gpu.md,
//     "Accuracy").
// The result is the STM / STT (and dxf/du for controls) of the same discrete map as
// `variational` and `dual`, equal to rounding; with the defaults, the same bits as `cuda`.
// Any width: state plus controls up to SENS_MAX_WIDTH (8) run at a compile-time width, wider
// models take each step in blocks of derivative directions (docs/gpu.md, "Width").
//
// Memory is bounded by the sub-trajectories in flight (at most 4 per worker: the integration
// waits for slow workers), the mesh is kept only when Problem::record_mesh asks, and a failure
// (of the integration, of a worker, or a cancellation through Problem::monitor) stops the work at
// once and surfaces its error. The worker threads are kept between propagations (one pool per
// worker count, owned by the backend object): starting 15 threads cost 2-3 ms on the 2-core dev
// VM, as much as the state integration of a few days of the seed orbit.
//
// Options: nsub (default 128), tail_nsub (16), reduce (chunked), chunk (16), threads (threads in
// all, the integrating one included; default: the hardware threads).
#pragma once

#include <memory>
#include <sens/backend.hpp>

SENS_BEGIN_NAMESPACE
namespace backends::parallel {

inline constexpr const char* name = "parallel";
inline constexpr const char* description =
    "the GPU paper's per-step algorithm on CPU threads (state on one thread, per-step STM/STT maps and their "
    "chain-rule reduction on the others)";
[[nodiscard]] std::unique_ptr<SensitivityBackend> create();

}  // namespace backends::parallel
SENS_END_NAMESPACE
