// sens: the per-step maths of the seed's heterogeneous algorithm (backends `parallel` and `cuda`).
//
// Arora, Russell and Vuduc integrate the state alone on the CPU, then re-take every accepted step
// j from (t_j, h_j, x_j) with the variational equations (seed Eq. 2, 3) started from (I, 0). The
// result is the map of that one Runge-Kutta step,
//
//   Phi1_j = d x_{j+1} / d x_j,   Phi2_j = d^2 x_{j+1} / d x_j^2,
//
// and the map of the whole trajectory is their chain-rule product (Eq. 4, 5; compose.hpp).
//
// Integrating Eq. 2-3 alongside the state through one RK8(7)13M step, with the right-hand side
// evaluated at a dual (order 1) or hyper-dual (order 2) point seeded with (Phi, Psi) = (I, 0), is
// the same arithmetic as taking that step on dual / hyper-dual numbers: both compute each stage
// combination y = x + h sum_q w_q k_q component by component, in the same order, and the
// derivative parts of the model's rhs at (x, Phi, Psi) are f_x Phi and f_x Psi + f_xx[Phi, Phi].
// So this file takes the step on Dual<W> / HyperDual<W> with exactly the combination order of
// rk87.hpp (left fold over the nonzero tableau entries in column order), and
//
//   * the value parts reproduce the CPU's state step bit for bit (IEEE double, no FMA
//     contraction: -ffp-contract=off on the host, --fmad=false under NVRTC);
//   * the product of the per-step maps equals the STM / STT of `variational` and `dual` to
//     rounding (they accumulate the product step by step, we form it as a tree).
//
// Controls held constant are treated as extra state with du/dt = 0: the map of a step acts on the
// extended variables z = (x, u), w = n + m, as the w x w matrix [Phi_x Phi_u; 0 I] and the
// w x w x w tensor whose rows i >= n vanish. Products of extended maps are extended maps, so the
// reduction runs in dimension w and the caller reads STM = rows/columns < n, dxf/du = rows < n,
// columns >= n, STT = indices < n.
//
// Map storage (one contiguous block of map_size(w, order) doubles): D = phi - I, d[i*w + j] (w*w),
// followed for order 2 by psi[i*w*w + j*w + k] (w*w*w, symmetric in j, k).
//
// Why D = phi - I and not phi: a step's STM is I + O(h). Stored as phi, its O(h) part is rounded
// to the absolute precision of 1 (1e-16), a relative error of 1e-16 / |h f_x| in the part that
// carries the information; over 1e4 steps of an eccentric orbit those errors, amplified by the
// along-track growth of the STM, cost three orders of magnitude (7.9e-10 against `dual` after
// 100 revolutions of the seed orbit, measured). Carried as D, every product keeps the relative
// precision of its small parts (the expm1 idea):
//   (I + Db)(I + Da) = I + (Da + Db + Db Da)                                         (Eq. 4)
//   psi = psi_a + Db psi_a + psi_b[I + Da, I + Da]                                  (Eq. 5)
// and I is added once, when the result is read (extract_result).
//
// This header is compiled by g++ (the `parallel` backend) and by NVRTC inside the `cuda` backend's
// kernels: no standard header, no heap, every function SENS_HD; the model's right-hand side is a
// template parameter, any callable f(double t, const S* x, const S* u, S* dxdt).
#pragma once

#include <sens/config.hpp>
#include <sens/integrator/rk87_tableau.hpp>
#include <sens/scalar/dual.hpp>
#include <sens/scalar/hyper_dual.hpp>

SENS_BEGIN_NAMESPACE
namespace stepwise {

// Doubles in one map of the extended dimension w: phi (w^2), and psi (w^3) for order 2.
SENS_HD constexpr int map_size(int w, int order) { return order == 2 ? w * w + w * w * w : w * w; }

namespace detail {

// Row r of the combination table: r = 1..12 is row r of a (input of stage r), r = 13 is b. These
// read the tableau only in constant expressions, which is what device code allows for a host
// constexpr array (CUDA C++ Programming Guide, "constexpr variables").
template <int R>
SENS_HD constexpr int row_nnz() {
  return R == 13 ? Rk87Tableau::b_nnz : Rk87Tableau::a_nnz[R];
}
template <int R, int Q>
SENS_HD constexpr int row_col() {
  return R == 13 ? Rk87Tableau::b_cols[Q] : Rk87Tableau::a_cols[R][Q];
}
template <int R, int Q>
SENS_HD constexpr double row_weight() {
  return R == 13 ? Rk87Tableau::b[row_col<R, Q>()] : Rk87Tableau::a[R][row_col<R, Q>()];
}
template <int R>
SENS_HD constexpr double node() {
  return Rk87Tableau::c[R];
}

// sum = ((w_0 k_{c_0,i} + w_1 k_{c_1,i}) + ...) + w_{q} k_{c_q,i}: the left fold of rk87_combine.
template <int R, int Q, class S>
SENS_HD inline void fold(S& sum, const S* k, int n, int i) {
  if constexpr (Q < row_nnz<R>()) {
    constexpr int col = row_col<R, Q>();
    constexpr double w = row_weight<R, Q>();
    if constexpr (Q == 0) {
      sum = w * k[col * n + i];
    } else {
      sum = sum + w * k[col * n + i];
    }
    fold<R, Q + 1>(sum, k, n, i);
  }
}

// Doubles in S when S is a plain array of doubles on which the stage combinations (double * S,
// S + S) act part by part with exactly the double operations (Dual, HyperDual), else 0: the
// combinations then run on the flat double array (the same bits, one tight loop instead of a loop
// over small structs and their temporaries; rk87_flat_width in rk87.hpp does the same on the host,
// with standard type traits that NVRTC lacks).
template <class S>
struct FlatWidth {
  static constexpr int value = 0;
};
template <int N>
struct FlatWidth<Dual<N>> {
  static constexpr int value = 1 + N;
  static_assert(sizeof(Dual<N>) == value * sizeof(double), "Dual<N> must be a plain array of doubles");
};
template <int N>
struct FlatWidth<HyperDual<N>> {
  static constexpr int value = 1 + N + N * (N + 1) / 2;
  static_assert(sizeof(HyperDual<N>) == value * sizeof(double), "HyperDual<N> must be a plain array of doubles");
};

// y_i = x_i + h * sum_q w_q k_{c_q, i} over the nonzero entries of row R.
template <int R, class S>
SENS_HD inline void combine(int n, double h, const S* x, const S* k, S* y) {
  constexpr int width = FlatWidth<S>::value;
  if constexpr (width > 0) {
    combine<R>(n * width, h, reinterpret_cast<const double*>(x), reinterpret_cast<const double*>(k),
               reinterpret_cast<double*>(y));
  } else {
    for (int i = 0; i < n; ++i) {
      S sum;
      fold<R, 0>(sum, k, n, i);
      y[i] = x[i] + h * sum;
    }
  }
}

// Stages R..12: input from row R of a, then k_R = f(t + c_R h, y).
template <int R, class S, class F>
SENS_HD inline void stages(F& f, int n, double t, double h, const S* x, const S* u, S* k, S* y) {
  if constexpr (R <= 12) {
    combine<R>(n, h, x, k, y);
    constexpr double c = node<R>();
    f(t + c * h, static_cast<const S*>(y), u, k + R * n);
    stages<R + 1>(f, n, t, h, x, u, k, y);
  }
}

}  // namespace detail

// One RK8(7)13M step from (t, x) with signed size h on any scalar S: x_new = the 8th-order
// solution, with the stage arithmetic of rk87_step. k holds 13 * n scalars, y n scalars (work).
template <class S, class F>
SENS_HD inline void rk87_take_step(F& f, int n, double t, double h, const S* x, const S* u, S* x_new, S* k, S* y) {
  f(t, x, u, k);
  detail::stages<1>(f, n, t, h, x, u, k, y);
  detail::combine<13>(n, h, x, k, x_new);
}

// The same step, returning the increment dx = h * sum_s b_s k_s instead of x + dx: its value part
// is what the state step adds (x_new = x + dx, the same operations), and its derivative parts,
// seeded with (I, 0), are Phi1 - I and Phi2 at full relative precision (forming I + small
// would round the small part to the absolute precision of 1).
template <class S, class F>
SENS_HD inline void rk87_take_step_increment(F& f, int n, double t, double h, const S* x, const S* u, S* dx, S* k,
                                             S* y) {
  f(t, x, u, k);
  detail::stages<1>(f, n, t, h, x, u, k, y);
  constexpr int width = detail::FlatWidth<S>::value;
  if constexpr (width > 0) {
    const double* kf = reinterpret_cast<const double*>(k);
    double* df = reinterpret_cast<double*>(dx);
    for (int i = 0; i < n * width; ++i) {
      double sum;
      detail::fold<13, 0>(sum, kf, n * width, i);
      df[i] = h * sum;
    }
  } else {
    for (int i = 0; i < n; ++i) {
      S sum;
      detail::fold<13, 0>(sum, k, n, i);
      dx[i] = h * sum;
    }
  }
}

// Order 1: the STM of step j in the extended variables (see the top of this file).
//   n <= NMAX state components, m = w - n <= W - n controls u (constant), W >= w.
//   phi_out: w*w doubles. x_next (optional, may be nullptr): the value part, = the CPU's state.
template <int NMAX, int W, class F>
SENS_HD inline void step_map1(F& f, int n, int w, double t, double h, const double* x, const double* u, double* phi_out,
                              double* x_next) {
  Dual<W> xs[NMAX], us[W], k[13 * NMAX], y[NMAX], dx[NMAX];
  for (int i = 0; i < n; ++i) xs[i] = Dual<W>::variable(x[i], i);
  for (int j = 0; j < w - n; ++j) us[j] = Dual<W>::variable(u[j], n + j);
  rk87_take_step_increment(f, n, t, h, static_cast<const Dual<W>*>(xs), static_cast<const Dual<W>*>(us), dx, k, y);
  for (int i = 0; i < n; ++i) {
    if (x_next != nullptr) x_next[i] = x[i] + dx[i].v;  // = the state step's x + h * sum
    for (int j = 0; j < w; ++j) phi_out[i * w + j] = dx[i].d[j];
  }
  for (int i = n; i < w; ++i)
    for (int j = 0; j < w; ++j) phi_out[i * w + j] = 0.0;
}

// Order 2: the STM and STT of step j in the extended variables; map_out holds
// map_size(w, 2) doubles (phi, then psi).
template <int NMAX, int W, class F>
SENS_HD inline void step_map2(F& f, int n, int w, double t, double h, const double* x, const double* u, double* map_out,
                              double* x_next) {
  HyperDual<W> xs[NMAX], us[W], k[13 * NMAX], y[NMAX], dx[NMAX];
  for (int i = 0; i < n; ++i) xs[i] = HyperDual<W>::variable(x[i], i);
  for (int j = 0; j < w - n; ++j) us[j] = HyperDual<W>::variable(u[j], n + j);
  rk87_take_step_increment(f, n, t, h, static_cast<const HyperDual<W>*>(xs), static_cast<const HyperDual<W>*>(us), dx,
                           k, y);
  double* d = map_out;
  double* psi = map_out + w * w;
  for (int i = 0; i < n; ++i) {
    if (x_next != nullptr) x_next[i] = x[i] + dx[i].v;
    for (int j = 0; j < w; ++j) d[i * w + j] = dx[i].g[j];
    for (int j = 0; j < w; ++j)
      for (int l = 0; l < w; ++l) psi[(i * w + j) * w + l] = dx[i].h[sym_index(j, l, W)];
  }
  for (int i = n; i < w; ++i) {
    for (int j = 0; j < w; ++j) d[i * w + j] = 0.0;
    for (int j = 0; j < w * w; ++j) psi[i * w * w + j] = 0.0;
  }
}

// The map of a zero-length segment: D = 0 (phi = I), psi = 0.
SENS_HD inline void identity_map(int w, int order, double* m) {
  for (int i = 0; i < map_size(w, order); ++i) m[i] = 0.0;
}

// out = later o earlier in the D = phi - I form (seed Eq. 4, and Eq. 5 for order 2):
//   D   = Da + Db + Db Da
//   psi_ijk = psi_a_ijk + sum_l Db_il psi_a_ljk + V_ijk,
//   V_ijk = sum_{l,m} psi_b_ilm (I + Da)_lj (I + Da)_mk = (I + Da)^T W_i, W_i = psi_b_i (I + Da),
// each product with I + Da done as "x + Da x" so that no 1 + small is ever rounded.
// The entries are computed by the three functions below, shared by the serial compose_map and
// the GPU's cooperative sequential fold (one thread per entry), so both do the same arithmetic.

// D entry e = i*w + j.
SENS_HD inline double compose_d_entry(int w, const double* db, const double* da, int e) {
  const int i = e / w, j = e % w;
  double s = 0.0;
  for (int l = 0; l < w; ++l) s += db[i * w + l] * da[l * w + j];
  return da[e] + db[e] + s;
}

// W entry q = (i*w + l)*w + k: psi_b_ilk + sum_m psi_b_ilm Da_mk.
SENS_HD inline double compose_w_entry(int w, const double* psi_b, const double* da, int q) {
  const int k = q % w;
  const double* row = psi_b + (q - k);
  double s = 0.0;
  for (int m = 0; m < w; ++m) s += row[m] * da[m * w + k];
  return row[k] + s;
}

// psi entry (i, j, k), given the slab W_i (w x w, W_i[l*w + k]).
SENS_HD inline double compose_psi_entry(int w, const double* db, const double* psi_a, const double* da,
                                        const double* wi, int i, int j, int k) {
  double s1 = 0.0, s2 = 0.0;
  for (int l = 0; l < w; ++l) {
    s1 += db[i * w + l] * psi_a[(l * w + j) * w + k];  // Db psi_a
    s2 += da[l * w + j] * wi[l * w + k];               // Da^T W_i
  }
  return psi_a[(i * w + j) * w + k] + s1 + (wi[j * w + k] + s2);
}

// Cost: order 1 w^3, order 2 3 w^4 + w^3 multiply-adds. out must not alias an input.
SENS_HD inline void compose_map(int w, int order, const double* later, const double* earlier, double* out) {
  const double* db = later;
  const double* da = earlier;
  if (order == 2) {
    const int ww = w * w;
    double* wi = out;  // scratch slab W_i lives in the D slot, which is written last
    for (int i = 0; i < w; ++i) {
      for (int q = 0; q < ww; ++q) wi[q] = compose_w_entry(w, later + ww, da, i * ww + q);
      for (int j = 0; j < w; ++j)
        for (int k = 0; k < w; ++k)
          out[ww + (i * w + j) * w + k] = compose_psi_entry(w, db, earlier + ww, da, wi, i, j, k);
    }
  }
  for (int e = 0; e < w * w; ++e) out[e] = compose_d_entry(w, db, da, e);
}

// compose_map for a width W known at compile time, with bit for bit the same result: every
// output entry is the same sum, its terms added in the same order (l, then m, ascending) from the
// same 0.0 start and finished with the same two additions. Only the loop nest differs: the
// innermost loop runs over the last index (k, or j for D), along contiguous memory and across
// independent entries, so that the compiler unrolls it and vectorises it without reassociating
// any sum (which -ffp-contract=off and the absence of -ffast-math forbid anyway). This is the
// host's product (`parallel`); the GPU, one thread per entry, keeps the entry functions above.
// At W = 6 it is 1.15x (order 2) and 1.5x (order 1) faster than compose_map on the 2-core dev VM
// (sens_stepwise_bench; 1.24x at order 2 with SENS_NATIVE). out must not alias an input.
template <int W>
SENS_HD inline void compose_map_fixed(int order, const double* later, const double* earlier, double* out) {
  constexpr int WW = W * W;
  const double* db = later;
  const double* da = earlier;
  if (order == 2) {
    const double* psi_b = later + WW;
    const double* psi_a = earlier + WW;
    double* psi = out + WW;
    double wi[WW];
    for (int i = 0; i < W; ++i) {
      for (int l = 0; l < W; ++l) {  // W_i[l][k] = psi_b_ilk + sum_m psi_b_ilm Da_mk
        const double* row = psi_b + (i * W + l) * W;
        double s[W];
        for (int k = 0; k < W; ++k) s[k] = 0.0;
        for (int m = 0; m < W; ++m) {
          const double c = row[m];
          for (int k = 0; k < W; ++k) s[k] += c * da[m * W + k];
        }
        for (int k = 0; k < W; ++k) wi[l * W + k] = row[k] + s[k];
      }
      for (int j = 0; j < W; ++j) {  // psi_ijk = (psi_a_ijk + (Db psi_a)_ijk) + (W_i_jk + (Da^T W_i)_jk)
        double s1[W], s2[W];
        for (int k = 0; k < W; ++k) s1[k] = s2[k] = 0.0;
        for (int l = 0; l < W; ++l) {
          const double b = db[i * W + l], a = da[l * W + j];
          const double* pa = psi_a + (l * W + j) * W;
          const double* wl = wi + l * W;
          for (int k = 0; k < W; ++k) {
            s1[k] += b * pa[k];
            s2[k] += a * wl[k];
          }
        }
        const double* pa = psi_a + (i * W + j) * W;
        for (int k = 0; k < W; ++k) psi[(i * W + j) * W + k] = pa[k] + s1[k] + (wi[j * W + k] + s2[k]);
      }
    }
  }
  for (int i = 0; i < W; ++i) {  // D_ij = (Da_ij + Db_ij) + sum_l Db_il Da_lj
    double s[W];
    for (int j = 0; j < W; ++j) s[j] = 0.0;
    for (int l = 0; l < W; ++l) {
      const double c = db[i * W + l];
      for (int j = 0; j < W; ++j) s[j] += c * da[l * W + j];
    }
    for (int j = 0; j < W; ++j) out[i * W + j] = da[i * W + j] + db[i * W + j] + s[j];
  }
}

SENS_HD inline void copy_map(int w, int order, const double* from, double* to) {
  for (int i = 0; i < map_size(w, order); ++i) to[i] = from[i];
}

// The sequential fold of `count` >= 1 consecutive maps stored back to back in time order:
// out = maps[count-1] o ... o maps[0], each product "step map o running product" (compose_map),
// so that the right factor of every product is the running product and the left one a single
// step's near-identity map (docs/gpu.md, "Accuracy"). tmp: map_size scratch; out must not alias
// maps or tmp. This is the first level of reduce=chunked: the GPU's sens_chunks does the same
// products with one block per chunk and one thread per output entry (the compose_*_entry
// functions above), and `parallel` the same products (compose_map_fixed) as each step's map is
// made, without storing the maps; the tests rebuild the GPU's result with it.
SENS_HD inline void fold_range(int w, int order, const double* maps, long long count, double* out, double* tmp) {
  const int ms = map_size(w, order);
  double* acc = out;
  double* next = tmp;
  copy_map(w, order, maps, acc);
  for (long long j = 1; j < count; ++j) {
    compose_map(w, order, maps + j * ms, acc, next);
    double* t = acc;
    acc = next;
    next = t;
  }
  if (acc != out) copy_map(w, order, acc, out);
}

}  // namespace stepwise
SENS_END_NAMESPACE
