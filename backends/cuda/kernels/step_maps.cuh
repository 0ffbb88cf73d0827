// sens backend `cuda`: the kernels, compiled at run time by NVRTC (never by the host compiler).
//
// The host (backends/cuda/src/nvrtc_compile.cpp) prepends, before including this file:
//   #define SENS_CUDA_ORDER 1 | 2     the sensitivity order
//   #define SENS_CUDA_N  n            state dimension of the model
//   #define SENS_CUDA_W  n + m        extended dimension (controls held constant)
//   #define SENS_CUDA_METHOD k        the integration method, int(sens::Method): 0 RK8(7)13M, 1 Verner 9(8)
//   #include "sens_model.hpp"         the model's own header text (Dynamics::device_source())
//   using SensModel = <type>;         its C++ type (Dynamics::device_type_name())
//
// Four kernels:
//   sens_step_maps  one thread per recorded step j: re-takes step j (of the method's tableau) from (t_j, h_j, x_j)
//                   on Dual / HyperDual numbers seeded with (I, 0) (stepwise.hpp) and writes the
//                   per-step map (seed Eq. 2-3 integrated over that one step).
//   sens_reduce     block b reduces maps [b B, (b+1) B) of its input in a balanced tree inside
//                   the block (seed Eq. 4, 5; the seed's "thread recursion") and writes one map.
//                   The input is overwritten (the tree works in place). (reduce=tree)
//   sens_chunks     one block per chunk of `chunk` consecutive steps folds their maps in time
//                   order, one thread per entry (reduce=chunked, the default).
//   sens_fold       one block folds chunk maps (or per-step maps, reduce=sequential) into the
//                   running product, in time order, across sub-trajectories.
// IEEE double throughout: the host compiles this with --fmad=false and without fast-math, so the
// value parts equal the CPU's state integration bit for bit.
#include <sens/backends/stepwise.hpp>
#include <sens/cuda/step_args.hpp>
#include <sens/cuda/tableau_of.hpp>

using SensStepArgs = sens::cuda_kernels::StepArgs;

static_assert(SensModel::state_dim == SENS_CUDA_N, "model state dimension differs from the host's");
static_assert(SensModel::state_dim + SensModel::control_dim == SENS_CUDA_W,
              "model control dimension differs from the host's");
static_assert(SensModel::param_count <= sens::cuda_kernels::max_params,
              "too many model parameters for the cuda backend");

struct SensDeviceRhs {
  const double* p;
  template <class T>
  __device__ void operator()(double t, const T* x, const T* u, T* dxdt) const {
    SensModel::template rhs<T>(t, x, u, p, dxdt);
  }
};

constexpr int sens_map_size = sens::map_size(SENS_CUDA_W, SENS_CUDA_ORDER);

extern "C" __global__ void sens_step_maps(const SensStepArgs a) {
  const long long j = static_cast<long long>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (j >= a.count) return;
  SensDeviceRhs f{a.p};
  const double* rec = a.records + j * (SENS_CUDA_N + 2);
  double* out = a.maps + j * sens_map_size;
  double* xn = a.x_next != nullptr ? a.x_next + j * SENS_CUDA_N : nullptr;
#if SENS_CUDA_ORDER == 2
  sens::stepwise::step_map2<SENS_CUDA_N, SENS_CUDA_W, SensTableau>(f, SENS_CUDA_N, SENS_CUDA_W, rec[0], rec[1], rec + 2,
                                                                   a.u, out, xn);
#else
  sens::stepwise::step_map1<SENS_CUDA_N, SENS_CUDA_W, SensTableau>(f, SENS_CUDA_N, SENS_CUDA_W, rec[0], rec[1], rec + 2,
                                                                   a.u, out, xn);
#endif
}

// Balanced tree within the block: at stride s, thread i (i % 2s == 0) replaces map i by
// map(i + s) o map(i); after log2(B) levels map 0 of the block is the product of all of them.
extern "C" __global__ void sens_reduce(const long long count, double* in, double* out) {
  const int tid = threadIdx.x;
  const long long base = static_cast<long long>(blockIdx.x) * blockDim.x;
  const long long left = count - base;
  const int valid = left < static_cast<long long>(blockDim.x) ? static_cast<int>(left) : static_cast<int>(blockDim.x);
  double* mine = in + (base + tid) * sens_map_size;
  double tmp[sens_map_size];
  for (int s = 1; s < valid; s <<= 1) {
    if ((tid & (2 * s - 1)) == 0 && tid + s < valid) {
      sens::compose_map(SENS_CUDA_W, SENS_CUDA_ORDER, mine + s * sens_map_size, mine, tmp);
      sens::copy_map(SENS_CUDA_W, SENS_CUDA_ORDER, tmp, mine);
    }
    __syncthreads();
  }
  if (tid == 0) sens::copy_map(SENS_CUDA_W, SENS_CUDA_ORDER, mine, out + blockIdx.x * sens_map_size);
}

// Maps staged in shared memory per batch of a fold: one coalesced load per batch instead of a
// global-memory latency per map; sized to stay within the 48 KB of static shared memory.
constexpr int sens_fold_fixed =
    2 * sens_map_size + (SENS_CUDA_ORDER == 2 ? SENS_CUDA_W * SENS_CUDA_W * SENS_CUDA_W : 0);
constexpr int sens_fold_room = (6000 - sens_fold_fixed) / sens_map_size;
constexpr int sens_fold_batch = sens_fold_room < 1 ? 1 : (sens_fold_room > 16 ? 16 : sens_fold_room);

struct SensFoldShared {
  double acc[2][sens_map_size];
  double map[sens_fold_batch * sens_map_size];
#if SENS_CUDA_ORDER == 2
  double w[SENS_CUDA_W * SENS_CUDA_W * SENS_CUDA_W];
#endif
};

// The block folds maps [0, count) into its running product sh.acc[cur], strictly in time order,
// acc = map_j o acc, one thread per output entry (stepwise::compose_*_entry: the arithmetic of
// compose_map). Returns the index of the buffer that holds the result. Every thread must call it.
__device__ inline int sens_fold_block(SensFoldShared& sh, int cur, const long long count, const double* maps) {
  constexpr int w = SENS_CUDA_W;
  constexpr int ww = w * w;
  const int tid = threadIdx.x, nt = blockDim.x;
  for (long long j0 = 0; j0 < count; j0 += sens_fold_batch) {
    const int nb = count - j0 < sens_fold_batch ? static_cast<int>(count - j0) : sens_fold_batch;
    __syncthreads();  // the previous batch is no longer read; acc is complete
    const double* src = maps + j0 * sens_map_size;
    for (int e = tid; e < nb * sens_map_size; e += nt) sh.map[e] = src[e];
    __syncthreads();
    for (int b = 0; b < nb; ++b) {
      const double* m = sh.map + b * sens_map_size;
      const double* da = sh.acc[cur];
      double* out = sh.acc[cur ^ 1];
#if SENS_CUDA_ORDER == 2
      for (int q = tid; q < w * ww; q += nt) sh.w[q] = sens::compose_w_entry(w, m + ww, da, q);
      __syncthreads();
      for (int q = tid; q < w * ww; q += nt) {
        const int k = q % w, jj = (q / w) % w, i = q / ww;
        out[ww + q] = sens::compose_psi_entry(w, m, da + ww, da, sh.w + i * ww, i, jj, k);
      }
#endif
      for (int e = tid; e < ww; e += nt) out[e] = sens::compose_d_entry(w, m, da, e);
      cur ^= 1;
      __syncthreads();  // out is complete before it is read as da (and sh.w before it is rewritten)
    }
  }
  return cur;
}

// First level of reduce=chunked (the default, docs/gpu.md "Accuracy"): block c folds the per-step
// maps [c * chunk, min((c + 1) * chunk, count)) of a sub-trajectory in time order, starting from
// the chunk's first map (the arithmetic of sens::fold_range on the CPU), into chunk map c.
extern "C" __global__ void sens_chunks(const long long count, const int chunk, const double* maps, double* out) {
  __shared__ SensFoldShared sh;
  const long long first = static_cast<long long>(blockIdx.x) * chunk;
  if (first >= count) return;  // the whole block leaves together
  const long long len = count - first < chunk ? count - first : chunk;
  const double* mine = maps + first * sens_map_size;
  for (int e = threadIdx.x; e < sens_map_size; e += blockDim.x) sh.acc[0][e] = mine[e];
  const int cur = sens_fold_block(sh, 0, len - 1, mine + sens_map_size);
  __syncthreads();
  for (int e = threadIdx.x; e < sens_map_size; e += blockDim.x) out[blockIdx.x * sens_map_size + e] = sh.acc[cur][e];
}

// Sequential fold (the second level of reduce=chunked, and all of reduce=sequential): one block
// folds the maps [0, count) (chunk maps, or per-step maps) into the running product acc (global,
// D form), which carries over from one sub-trajectory to the next; the launches are ordered by
// events.
extern "C" __global__ void sens_fold(const long long count, const double* maps, double* acc) {
  __shared__ SensFoldShared sh;
  for (int e = threadIdx.x; e < sens_map_size; e += blockDim.x) sh.acc[0][e] = acc[e];
  const int cur = sens_fold_block(sh, 0, count, maps);
  __syncthreads();
  for (int e = threadIdx.x; e < sens_map_size; e += blockDim.x) acc[e] = sh.acc[cur][e];
}
