// sens backend `cuda`: the GPU batch, one whole trajectory per GPU thread. The
// argument block, the layout of the rows and results, and the per-thread worker, in one NVRTC-safe
// header (no standard header, every function SENS_HD) that three places compile:
//   * NVRTC, inside the kernel sens_batch (batch.cuh, included as <sens/cuda/batch_kernel.hpp>);
//   * the host side of the backend (src/batch_run.cpp, as "batch_kernel.hpp"), for the layout;
//   * the tests, which run the same worker on the CPU (tests/parallel/test_cuda_batch.cpp).
//
// A row is one Problem: x0 (n), the constant controls u (m), the model's parameters (np), t0, tf,
// back to back (BatchArgs::row_doubles = n + m + np + 2 doubles), and its IntegratorOptions. The
// worker seeds z = (x0, u) as the CPU backends `dual` (order 1: Dual<w>, w = n + m) and
// `hyperdual` (order 2: HyperDual<w>) do (diff::seed with every input on its own slot), and
// integrates the n state components with the integrator's own adaptive driver (integrator/driver.hpp:
// begin / attempt, step-size control on the real parts of all n components, as
// PropagationMap::integrate does on the CPU). So a trajectory takes the CPU's steps, with the CPU's
// arithmetic (IEEE double, no FMA contraction), and its result equals `dual` / `hyperdual` to the
// rounding of the model's transcendental functions (bit for bit for + - * / sqrt).
//
// What comes back per row: the final scalars as flat doubles (n * batch_parts(w, order):
// value, then the w first derivatives, then, at order 2, the w (w + 1) / 2 distinct second
// derivatives of HyperDual's packed upper triangle: the STT's symmetry halves what is carried and
// written), and the IntegrationStats (status, steps, rejected steps, rhs evaluations, t_end,
// last step). The host scatters them into Result with the CPU's own functions (diff::scatter_*,
// store_jacobian, store_hessian).
//
// Load balance: a thread takes the next row from a counter (`take`, an atomicAdd on the device)
// as soon as its own trajectory ends, and the rows of a thread never leave the one step loop of
// run(): trajectories of different lengths keep every thread busy, and a warp diverges only
// while one of its threads stores a row and starts the next (two rhs evaluations, against 13 per
// step, 16 with Verner 9(8)).
#pragma once

#include <sens/config.hpp>
#include <sens/diff/seeds.hpp>
#include <sens/integrator/erk.hpp>
#include <sens/integrator/options.hpp>
#include <sens/scalar/dual.hpp>
#include <sens/scalar/hyper_dual.hpp>

SENS_BEGIN_NAMESPACE
namespace cuda_kernels {

// Doubles per scalar of the batch at extended width w: Dual<w> (order 1) or HyperDual<w> (order 2).
SENS_HD constexpr int batch_parts(int w, int order) { return order == 1 ? 1 + w : 1 + w + w * (w + 1) / 2; }

// The kernel reads the host's IntegratorOptions and writes IntegrationStats as they are: NVRTC and
// the host compiler must lay them out alike (LP64 both: long is 8 bytes).
static_assert(sizeof(IntegratorOptions) == 10 * 8, "IntegratorOptions: 8 doubles, a long and a bool (padded)");
static_assert(sizeof(IntegrationStats) == 6 * 8, "IntegrationStats: a status, 3 longs and 2 doubles");

// Passed by value to sens_batch: one chunk of rows (indices local to the chunk).
struct BatchArgs {
  long long count;                   // rows in the chunk
  int row_doubles;                   // n + m + np + 2
  const double* rows;                // count * row_doubles, device memory
  const IntegratorOptions* options;  // count, device memory
  double* out;                       // count * n * batch_parts(w, order), device memory
  IntegrationStats* stats;           // count, device memory
  unsigned long long* next;          // the chunk's work counter, 0 at launch
};

template <int W, int ORDER>
struct BatchScalarOf {
  using type = Dual<W>;
};
template <int W>
struct BatchScalarOf<W, 2> {
  using type = HyperDual<W>;
};

// One GPU thread (or, in the tests, the CPU): the state of the trajectory it integrates and its
// workspace. Model is the model struct (sens/model.hpp), N its state dimension, W = N + controls,
// T the tableau of the integration method (every row of a batch uses the same one).
template <class Model, int N, int W, int ORDER, class T = Rk87Tableau>
struct BatchWorker {
  using S = typename BatchScalarOf<W, ORDER>::type;
  static constexpr int M = W - N;
  static constexpr int P = batch_parts(W, ORDER);
  static_assert(FlatParts<S>::value == P, "batch_parts must describe the batch scalar");
  static_assert(N >= 1 && M >= 0, "the batch needs n >= 1 states and m >= 0 controls");

  // The model's rhs with the row's controls and parameters bound (u in the batch scalar, as the
  // CPU's BoundRhs; the parameters as plain doubles read from the row).
  struct Rhs {
    const S* u;
    const double* p;
    SENS_HD void operator()(double t, const S* x, S* dxdt) const { Model::template rhs<S>(t, x, u, p, dxdt); }
  };

  S work[erk::workspace_size<T>(N)];  // x0 is seeded into its last N scalars
  S u[M > 0 ? M : 1];                 // the seeded controls
  erk::Integration<S> it;             // the trajectory in flight
  IntegratorOptions opt;              // its options
  const double* p = nullptr;          // its parameters (in the row)

  // Seeds row r and starts its integration; false when it ends at once (tf == t0, or a
  // non-finite f(t0, x0)).
  SENS_HD bool start(const BatchArgs& a, long long r) {
    const double* row = a.rows + r * a.row_doubles;
    opt = a.options[r];
    p = row + W;
    const diff::Seeds seeds = diff::Seeds::all(W);
    S* x0 = work + (erk::workspace_size<T>(N) - N);
    diff::seed(seeds, row, 0, N, x0);
    diff::seed(seeds, row + N, N, M, u);
    Rhs f{u, p};
    return erk::begin<T>(f, N, N, row[a.row_doubles - 2], row[a.row_doubles - 1], static_cast<const S*>(x0), opt, work,
                         it);
  }

  // Writes row r's final scalars (flat) and its statistics.
  SENS_HD void store(const BatchArgs& a, long long r) const {
    double* o = a.out + r * (N * P);
    const double* src = reinterpret_cast<const double*>(it.xc);
    for (int e = 0; e < N * P; ++e) o[e] = src[e];
    a.stats[r] = it.st;
  }

  // Integrates rows take(), take(), ... until take() returns a row >= a.count. One loop: each
  // pass makes one attempt of the trajectory in flight, or stores the finished one and starts the
  // next, so that the threads of a warp stay in step whatever their trajectories' lengths.
  template <class Take>
  SENS_HD void run(const BatchArgs& a, Take&& take) {
    long long r = -1;
    bool running = false;
    for (;;) {
      if (running) {
        Rhs f{u, p};
        erk::NoObserver none;
        running = erk::attempt<T>(f, N, N, opt, it, none);
        continue;
      }
      if (r >= 0) store(a, r);
      r = take();
      if (r >= a.count) break;
      running = start(a, r);
    }
  }
};

}  // namespace cuda_kernels
SENS_END_NAMESPACE
