// sens: the sensitivity maps of trajectory segments and their chain rule (the GPU paper, Arora,
// Russell and Vuduc, Eq. 4 and 5), the one product the per-step backends (`parallel`, `cuda`)
// compose with.
//
// For the flow x(t_b) = F_b(x(t_a)) over [t_a, t_b] write phi_b = dF_b/dx (w x w) and
// psi_b = d^2 F_b / dx^2 (w x w x w); likewise phi_a, psi_a for an earlier segment. The map of
// "a first, then b" follows from the chain rule:
//
//   phi_ij  = sum_l  phi_b_il phi_a_lj                                                   (Eq. 4)
//   psi_ijk = sum_l  phi_b_il psi_a_ljk  +  sum_{l,m} psi_b_ilm phi_a_lj phi_a_mk        (Eq. 5)
//
// Controls held constant are extra variables with du/dt = 0: a segment's map acts on z = (x, u),
// w = n + m, as the matrix [Phi_x Phi_u; 0 I] and the tensor whose rows i >= n vanish; products of
// such extended maps are extended maps, and STM = rows/columns < n, dxf/du = rows < n, columns
// >= n, STT = indices < n.
//
// Storage, one contiguous block of map_size(w, order) doubles: D = phi - I, d[i*w + j] (w*w),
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
// and I is added once, when the result is read.
//
// NVRTC-safe: no standard header, every function SENS_HD (the GPU folds with the entry functions).
// The textbook phi form is kept only as a test oracle (tests/support/compose_oracle.hpp).
#pragma once

#include <sens/config.hpp>

SENS_BEGIN_NAMESPACE

// Doubles in one map of the extended dimension w: D (w^2), and psi (w^3) for order 2.
SENS_HD constexpr int map_size(int w, int order) { return order == 2 ? w * w + w * w * w : w * w; }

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

SENS_END_NAMESPACE
