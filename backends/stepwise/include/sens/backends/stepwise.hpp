// sens: the per-step maps of the GPU paper's heterogeneous algorithm (backends `parallel` and
// `cuda`).
//
// Arora, Russell and Vuduc integrate the state alone on the CPU, then re-take every accepted step
// j from (t_j, h_j, x_j) with the variational equations (their Eq. 2, 3) started from (I, 0). The
// result is the map of that one Runge-Kutta step,
//
//   Phi1_j = d x_{j+1} / d x_j,   Phi2_j = d^2 x_{j+1} / d x_j^2,
//
// and the map of the whole trajectory is their chain-rule product (Eq. 4, 5;
// sens/sensitivity/compose.hpp, which also documents the D = phi - I storage and the extended
// variables z = (x, u) of constant controls).
//
// Integrating Eq. 2-3 alongside the state through one Runge-Kutta step of the run's method (the
// tableau T, a template parameter: Rk87Tableau, the default, or Verner98Tableau), with the right-hand side
// evaluated at a dual (order 1) or hyper-dual (order 2) point seeded with (Phi, Psi) = (I, 0), is
// the same arithmetic as taking that step on dual / hyper-dual numbers: both compute each stage
// combination y = x + h sum_q w_q k_q component by component, in the same order, and the
// derivative parts of the model's rhs at (x, Phi, Psi) are f_x Phi and f_x Psi + f_xx[Phi, Phi].
// So the step is taken with the integrator's own stage arithmetic (erk::step_increment, the
// source the host driver runs), and
//
//   * the value parts reproduce the CPU's state step bit for bit (IEEE double, no FMA
//     contraction: -ffp-contract=off on the host, --fmad=false under NVRTC);
//   * the product of the per-step maps equals the STM / STT of `variational` and `dual` to
//     rounding (they accumulate the product step by step, these backends in chunks).
//
// Extended dimensions w beyond the scalar family's SENS_MAX_WIDTH are seeded in blocks
// (sens/diff/seeds.hpp): several evaluations of the step, the same bits.
//
// This header is compiled by g++ (the `parallel` backend) and by NVRTC inside the `cuda` backend's
// kernels: no standard header, no heap, every function SENS_HD; the model's right-hand side is a
// template parameter, any callable f(double t, const S* x, const S* u, S* dxdt).
#pragma once

#include <sens/config.hpp>
#include <sens/diff/seeds.hpp>
#include <sens/integrator/erk.hpp>
#include <sens/scalar/dual.hpp>
#include <sens/scalar/hyper_dual.hpp>
#include <sens/sensitivity/compose.hpp>

SENS_BEGIN_NAMESPACE
namespace stepwise {

// Storage of one step map in the scalar S: x (n), u (m), the stages k (T::stages n), the stage state y
// (n) and the increment dx (n) (fixed-size arrays on the device, vectors on the host beyond
// SENS_MAX_WIDTH).
template <class S>
struct StepScratch {
  S* xs;
  S* us;
  S* k;
  S* y;
  S* dx;
};

namespace detail {

// f(t, x, dxdt) with the controls u bound, the callable the integrator's stepper takes.
template <class F, class S>
struct BoundControls {
  F& f;
  const S* u;
  SENS_HD void operator()(double t, const S* x, S* dxdt) const { f(t, x, u, dxdt); }
};

// One step in the scalar S from x seeded as `seeds` says (inputs 0..n-1: x, n..w-1: u);
// s.dx gets the increment x_new - x.
template <class T, class S, class F>
SENS_HD inline void seeded_step(F& f, const diff::Seeds& seeds, int n, int w, double t, double h, const double* x,
                                const double* u, const StepScratch<S>& s) {
  diff::seed(seeds, x, 0, n, s.xs);
  diff::seed(seeds, u, n, w - n, s.us);
  BoundControls<F, S> g{f, s.us};
  erk::step_increment<T>(g, n, t, h, static_cast<const S*>(s.xs), s.dx, s.k, s.y);
}

}  // namespace detail

// Order 1: the STM of step j in the extended variables, as D = phi - I (compose.hpp), for
// n state components and m = w - n constant controls u. W is the dual width of one evaluation:
// W >= w takes one, below that first-order blocks of W <= SENS_MAX_WIDTH inputs.
// d_out: w*w doubles. x_next (optional, may be nullptr): the value part, = the CPU's state. T: the
// tableau of the run's method.
template <int W, class T = Rk87Tableau, class F>
SENS_HD inline void step_map1(F& f, int n, int w, double t, double h, const double* x, const double* u, double* d_out,
                              double* x_next, const StepScratch<Dual<W>>& s) {
  const int blocks = w <= W ? 1 : diff::first_order_blocks(w);
  for (int b = 0; b < blocks; ++b) {
    const diff::Seeds seeds = w <= W ? diff::Seeds::all(w) : diff::first_order_block(w, b);
    detail::seeded_step<T>(f, seeds, n, w, t, h, x, u, s);
    diff::scatter_first(seeds, static_cast<const Dual<W>*>(s.dx), n, d_out, w);
  }
  for (int i = 0; i < n; ++i)
    if (x_next != nullptr) x_next[i] = x[i] + s.dx[i].v;  // = the state step's x + h * sum
  for (int i = n; i < w; ++i)
    for (int j = 0; j < w; ++j) d_out[i * w + j] = 0.0;
}

// Order 2: the STM (as D) and the STT of step j in the extended variables; map_out holds
// map_size(w, 2) doubles (D, then psi). W: the hyper-dual width of one evaluation (W >= w: one;
// below, second-order blocks, which need W == SENS_MAX_WIDTH).
template <int W, class T = Rk87Tableau, class F>
SENS_HD inline void step_map2(F& f, int n, int w, double t, double h, const double* x, const double* u, double* map_out,
                              double* x_next, const StepScratch<HyperDual<W>>& s) {
  double* d = map_out;
  double* psi = map_out + w * w;
  const int blocks = w <= W ? 1 : diff::second_order_blocks(w);
  for (int b = 0; b < blocks; ++b) {
    const diff::Seeds seeds = w <= W ? diff::Seeds::all(w) : diff::second_order_block(w, b);
    detail::seeded_step<T>(f, seeds, n, w, t, h, x, u, s);
    diff::scatter_first(seeds, static_cast<const HyperDual<W>*>(s.dx), n, d, w);
    diff::scatter_second(seeds, static_cast<const HyperDual<W>*>(s.dx), n, psi, w);
  }
  for (int i = 0; i < n; ++i)
    if (x_next != nullptr) x_next[i] = x[i] + s.dx[i].v;
  for (int i = n; i < w; ++i) {
    for (int j = 0; j < w; ++j) d[i * w + j] = 0.0;
    for (int j = 0; j < w * w; ++j) psi[i * w * w + j] = 0.0;
  }
}

// The same maps with their scratch on the stack, for n <= NMAX and w <= W (one evaluation): the
// GPU's kernels and the fixed-width host path.
template <int NMAX, int W, class T = Rk87Tableau, class F>
SENS_HD inline void step_map1(F& f, int n, int w, double t, double h, const double* x, const double* u, double* d_out,
                              double* x_next) {
  Dual<W> xs[NMAX], us[W], k[T::stages * NMAX], y[NMAX], dx[NMAX];
  step_map1<W, T>(f, n, w, t, h, x, u, d_out, x_next, StepScratch<Dual<W>>{xs, us, k, y, dx});
}
template <int NMAX, int W, class T = Rk87Tableau, class F>
SENS_HD inline void step_map2(F& f, int n, int w, double t, double h, const double* x, const double* u, double* map_out,
                              double* x_next) {
  HyperDual<W> xs[NMAX], us[W], k[T::stages * NMAX], y[NMAX], dx[NMAX];
  step_map2<W, T>(f, n, w, t, h, x, u, map_out, x_next, StepScratch<HyperDual<W>>{xs, us, k, y, dx});
}

}  // namespace stepwise
SENS_END_NAMESPACE
