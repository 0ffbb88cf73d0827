// sens backend `cuda`: the GPU batch with one trajectory per group of G threads (lanes) that share
// its workspace in shared memory. NVRTC-safe like batch_kernel.hpp (no standard header, every
// function SENS_HD), compiled by NVRTC inside the kernel sens_batch_group (batch.cuh) and by the
// host compiler for the tests, where one thread plays the G lanes in turn.
//
// Why groups: one whole trajectory per thread (BatchWorker) keeps the integrator's workspace,
// 18 n Dual<w> or HyperDual<w> numbers (6 KB or 24 KB for n = 6), in local memory, and a kernel
// whose threads each stream 6-24 KB per step through L1 runs at a few percent of the chip
// (Nsight Compute, H100: 0.11 issued instructions per cycle and scheduler, 55 % of the stall
// cycles waiting on local-memory loads). A group keeps that workspace once, in shared memory, in
// the CPU's layout, and splits the work of a step among its lanes:
//   * the stage combinations, the compensated update and the copies run element by element over
//     the flat arrays of doubles (GroupAlgebra: the integrator's operations, erk::SerialAlgebra's
//     elements, so the same bits);
//   * the right-hand side runs once per derivative direction: at order 1 lane j evaluates the
//     model in Dual<1> seeded with direction j of the stage state (its value part and its part j),
//     at order 2 lane q evaluates it in HyperPair for the q-th entry (j, k) of the packed Hessian.
//     Forward mode never mixes directions, and the rules of Dual<1> and HyperPair are those of
//     Dual<w>'s part j and HyperDual<w>'s entry (j, k) (tests/core/test_scalar_agreement.cpp), so
//     the parts each lane writes are the full scalar's bits;
//   * every control decision (the error norm, accept or reject, the next step, the end) is
//     computed by every lane from the shared values, the same operations on the same numbers,
//     so the lanes of a group never disagree and need no vote.
// The driver is erk's own (begin / attempt) with this algebra and this rhs: a trajectory takes the
// CPU's steps with the CPU's arithmetic, the same as BatchWorker and as `dual` / `hyperdual`.
// A model whose rhs branches on whether an argument is constant in every direction (pow of two
// derivative scalars, derivative_scalar.hpp) would see that test per direction here; the in-tree
// models do not.
//
// Every phase that writes the shared workspace is bracketed by the group's barrier: before (no
// lane still reads what it overwrites) and after (every lane sees it).
#pragma once

#include <sens/config.hpp>
#if defined(__CUDACC_RTC__)
#include <sens/cuda/batch_kernel.hpp>
#else
#include "batch_kernel.hpp"
#endif
#include <sens/integrator/erk.hpp>
#include <sens/scalar/dual.hpp>
#include <sens/scalar/hyper_dual.hpp>
#include <sens/scalar/hyper_pair.hpp>

SENS_BEGIN_NAMESPACE
namespace cuda_kernels {

// Lanes per group: W directions at order 1 (at most SENS_MAX_WIDTH = 8), a warp at order 2 (w (w + 1)
// / 2 Hessian entries, 21 for w = 6).
SENS_HD constexpr int group_lanes(int order) { return order == 1 ? 8 : 32; }

// The lanes of one group. On the device the calling thread is lane `lane`, and `mask` names its
// group's threads in the warp; on the host one thread plays every lane in turn.
template <int G>
struct Lanes {
  int lane = 0;
  unsigned mask = 0xffffffffu;
#if defined(__CUDA_ARCH__)
  SENS_HD void sync() const { __syncwarp(mask); }
  template <class F>
  SENS_HD void each(F&& f) const {
    f(lane);
  }
  // Whether `ok` holds on every lane of the group (each lane its own).
  SENS_HD bool all(bool ok) const { return __all_sync(mask, ok) != 0; }
  // erk::detail::max_or_nan over the group's lanes, on every lane.
  SENS_HD double max_or_nan(double v) const {
#pragma unroll
    for (int d = G / 2; d > 0; d /= 2) v = erk::detail::max_or_nan(v, __shfl_xor_sync(mask, v, d, G));
    return v;
  }
#else
  SENS_HD void sync() const {}
  template <class F>
  SENS_HD void each(F&& f) const {
    for (int l = 0; l < G; ++l) f(l);
  }
  SENS_HD bool all(bool ok) const { return ok; }           // `ok` gathered over every lane by each()
  SENS_HD double max_or_nan(double v) const { return v; }  // likewise
#endif
};

// erk's vector operations spread over the lanes, element by element (erk::SerialAlgebra). N is the
// state dimension (the driver's n): the loops over a lane's elements have compile-time trip counts
// and unroll, so that a lane's independent element sums are in flight together.
template <int N, int G>
struct GroupAlgebra {
  Lanes<G> lanes;

  // f(i) for the elements i = l, l + G, ... < M of lane l.
  template <int M, class F>
  SENS_HD void elements(int l, F&& f) const {
#if defined(__CUDA_ARCH__)
#pragma unroll
#endif
    for (int q = 0; q < (M + G - 1) / G; ++q) {
      const int i = l + q * G;
      if (i < M) f(i);
    }
  }

  template <class T, int R, class S>
  SENS_HD void combine(int, double h, const S* x, const S* k, S* y) const {
    constexpr int m = N * FlatParts<S>::value;
    const double* xf = reinterpret_cast<const double*>(x);
    const double* kf = reinterpret_cast<const double*>(k);
    double* yf = reinterpret_cast<double*>(y);
    lanes.sync();
    lanes.each(
        [&](int l) { elements<m>(l, [&](int i) { yf[i] = erk::detail::combine_element<T, R>(m, h, xf, kf, i); }); });
    lanes.sync();
  }
  template <class T, class S>
  SENS_HD void compensated_update(int, double h, const S* x, const S* e, const S* k, S* x_new, S* e_new) const {
    constexpr int m = N * FlatParts<S>::value;
    const double* xf = reinterpret_cast<const double*>(x);
    const double* ef = reinterpret_cast<const double*>(e);
    const double* kf = reinterpret_cast<const double*>(k);
    double* yf = reinterpret_cast<double*>(x_new);
    double* enf = reinterpret_cast<double*>(e_new);
    lanes.sync();
    lanes.each([&](int l) {
      elements<m>(l, [&](int i) { erk::detail::compensated_element<T>(m, h, xf, ef, kf, yf, enf, i); });
    });
    lanes.sync();
  }
  template <class S>
  SENS_HD void assign(int, const S* from, S* to) const {
    constexpr int m = N * FlatParts<S>::value;
    const double* ff = reinterpret_cast<const double*>(from);
    double* tf = reinterpret_cast<double*>(to);
    lanes.sync();
    lanes.each([&](int l) { elements<m>(l, [&](int i) { tf[i] = ff[i]; }); });
    lanes.sync();
  }
  template <class S>
  SENS_HD void zero(int, S* to) const {
    lanes.sync();
    lanes.each([&](int l) { elements<N>(l, [&](int i) { to[i] = S(0.0); }); });
    lanes.sync();
  }
  // By components with S's own operators, as erk::SerialAlgebra::axpy.
  template <class S>
  SENS_HD void axpy(int, const S* x, double a, const S* f, S* y) const {
    lanes.sync();
    lanes.each([&](int l) { elements<N>(l, [&](int i) { y[i] = x[i] + a * f[i]; }); });
    lanes.sync();
  }
  // Each lane its components' ratios, then the group's NaN-keeping max (the serial norm's value:
  // a max does not depend on the order).
  template <class T, class S>
  SENS_HD double error_norm(int n, int n_err, double h, const S* x, const S* x_new, const S* k,
                            const IntegratorOptions& opt) const {
    double norm = 0.0;
    lanes.each([&](int l) {
      for (int i = l; i < n_err; i += G)
        norm = erk::detail::max_or_nan(
            norm, erk::detail::error_ratio<T>(erk::detail::make_int_seq<T::e_nnz>{}, n, i, h, x, x_new, k, opt));
    });
    return lanes.max_or_nan(norm);
  }
  // Each lane checks its elements; the group votes (a read only: no barrier needed before it).
  template <class S>
  SENS_HD bool parts_finite(int, const S* v) const {
    constexpr int m = N * FlatParts<S>::value;
    const double* vf = reinterpret_cast<const double*>(v);
    bool ok = true;
    lanes.each([&](int l) { elements<m>(l, [&](int i) { ok = ok && ::sens::detail::is_finite(vf[i]); }); });
    return lanes.all(ok);
  }
};

// The model's rhs of the group, one derivative direction (order 1) or Hessian entry (order 2) per
// lane; u and p are the row's controls and parameters as doubles (the controls' seeds are known:
// control c is input N + c).
template <class Model, int N, int W, int ORDER, int G>
struct GroupRhs;

template <class Model, int N, int W, int G>
struct GroupRhs<Model, N, W, 1, G> {
  static constexpr int M = W - N;
  Lanes<G> lanes;
  const double* u;
  const double* p;
  SENS_HD void operator()(double t, const Dual<W>* x, Dual<W>* dxdt) const {
    lanes.sync();
    lanes.each([&](int l) {
      for (int j = l; j < W; j += G) {
        Dual<1> xr[N], ur[M > 0 ? M : 1], fr[N];
        for (int i = 0; i < N; ++i) {
          xr[i].v = x[i].v;
          xr[i].d[0] = x[i].d[j];
        }
        for (int c = 0; c < M; ++c) {
          ur[c].v = u[c];
          ur[c].d[0] = j == N + c ? 1.0 : 0.0;
        }
        Model::template rhs<Dual<1>>(t, xr, ur, p, fr);
        for (int i = 0; i < N; ++i) {
          dxdt[i].d[j] = fr[i].d[0];
          if (j == 0) dxdt[i].v = fr[i].v;
        }
      }
    });
    lanes.sync();
  }
};

template <class Model, int N, int W, int G>
struct GroupRhs<Model, N, W, 2, G> {
  static constexpr int M = W - N, H = W * (W + 1) / 2;
  Lanes<G> lanes;
  const double* u;
  const double* p;
  SENS_HD void operator()(double t, const HyperDual<W>* x, HyperDual<W>* dxdt) const {
    lanes.sync();
    lanes.each([&](int l) {
      for (int q = l; q < H; q += G) {
        int j = 0;  // (j, k) with sym_index(j, k, W) == q
        while (sym_index(j, W - 1, W) < q) ++j;
        const int k = j + (q - sym_index(j, j, W));
        HyperPair xr[N], ur[M > 0 ? M : 1], fr[N];
        for (int i = 0; i < N; ++i) {
          xr[i].v = x[i].v;
          xr[i].e1 = x[i].g[j];
          xr[i].e2 = x[i].g[k];
          xr[i].e12 = x[i].h[q];
        }
        for (int c = 0; c < M; ++c) {
          ur[c].v = u[c];
          ur[c].e1 = j == N + c ? 1.0 : 0.0;
          ur[c].e2 = k == N + c ? 1.0 : 0.0;
          ur[c].e12 = 0.0;
        }
        Model::template rhs<HyperPair>(t, xr, ur, p, fr);
        for (int i = 0; i < N; ++i) {
          dxdt[i].h[q] = fr[i].e12;
          if (j == k) dxdt[i].g[j] = fr[i].e1;
          if (q == 0) dxdt[i].v = fr[i].v;
        }
      }
    });
    lanes.sync();
  }
};

// One group of G lanes and the trajectory it integrates; `work` is the group's workspace
// (erk::workspace_size<T>(N) scalars, shared memory on the device).
template <class Model, int N, int W, int ORDER, class T = Rk87Tableau, int G = group_lanes(ORDER)>
struct GroupWorker {
  using S = typename BatchScalarOf<W, ORDER>::type;
  static constexpr int M = W - N;
  static constexpr int P = batch_parts(W, ORDER);
  static constexpr long WS = erk::workspace_size<T>(N);
  static_assert(FlatParts<S>::value == P, "batch_parts must describe the batch scalar");
  static_assert(N >= 1 && M >= 0 && W <= 8, "the batch needs n >= 1 states, m >= 0 controls, n + m <= 8");

  S* work = nullptr;
  Lanes<G> lanes;
  erk::Integration<S> it;
  IntegratorOptions opt;
  const double* row = nullptr;

  SENS_HD GroupRhs<Model, N, W, ORDER, G> rhs() const { return {lanes, row + N, row + W}; }
  SENS_HD GroupAlgebra<N, G> algebra() const { return {lanes}; }

  // Seeds row r (x0 with every input on its own slot, as diff::seed with Seeds::all(W)) into the
  // last N scalars of the workspace and starts its integration; false when it ends at once.
  SENS_HD bool start(const BatchArgs& a, long long r) {
    row = a.rows + r * a.row_doubles;
    opt = a.options[r];
    S* x0 = work + (WS - N);
    double* xf = reinterpret_cast<double*>(x0);
    lanes.sync();
    lanes.each([&](int l) {
      for (int e = l; e < N * P; e += G) {
        const int i = e / P, part = e % P;
        xf[e] = part == 0 ? row[i] : (part == 1 + i ? 1.0 : 0.0);
      }
    });
    lanes.sync();
    auto f = rhs();
    const auto alg = algebra();
    return erk::begin<T>(f, N, N, row[a.row_doubles - 2], row[a.row_doubles - 1], static_cast<const S*>(x0), opt, work,
                         it, alg);
  }

  // Writes row r's final scalars (flat) and its statistics.
  SENS_HD void store(const BatchArgs& a, long long r) const {
    double* o = a.out + r * (N * P);
    const double* src = reinterpret_cast<const double*>(it.xc);
    lanes.each([&](int l) {
      for (int e = l; e < N * P; e += G) o[e] = src[e];
      if (l == 0) a.stats[r] = it.st;
    });
  }

  // As BatchWorker::run, with every lane of the group in the same loop; take() returns the same
  // row to every lane of the group.
  template <class Take>
  SENS_HD void run(const BatchArgs& a, Take&& take) {
    long long r = -1;
    bool running = false;
    for (;;) {
      if (running) {
        auto f = rhs();
        const auto alg = algebra();
        erk::NoObserver none;
        running = erk::attempt<T>(f, N, N, opt, it, none, alg);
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
