// sens: seeding derivative directions and reading them back (the derivative toolkit's core).
//
// Every exact derivative in sens is "seed the inputs, evaluate in the scalar type, scatter the
// derivative parts": the inputs z = (z_0 .. z_{w-1}) of a map y = F(z) become dual (first order)
// or hyper-dual (second order) numbers whose derivative slot s is input k = seeds.input(s); one
// evaluation of F in that scalar then carries dy/dz_k in slot s (and d2y/dz_k dz_l in the slot
// pair). The scalars of the closed family have at most SENS_MAX_WIDTH slots, so derivatives with
// respect to more inputs take several evaluations, each seeding a block of inputs ("stride", as
// in Ceres's dynamic autodiff):
//   first order:  consecutive blocks of SENS_MAX_WIDTH inputs;
//   second order: one block when w <= SENS_MAX_WIDTH, else every pair of half-width blocks,
//                 which covers every (k, l) pair.
// A slot's derivative arithmetic does not depend on the other slots, so a blocked evaluation
// gives the same bits as one evaluation over all inputs would.
//
// NVRTC-safe (no standard header): the per-step maps of the GPU seed with it too.
#pragma once

#include <sens/config.hpp>
#include <sens/scalar/dual.hpp>
#include <sens/scalar/hyper_dual.hpp>

SENS_BEGIN_NAMESPACE
namespace diff {

// The inputs seeded in one evaluation: up to two ranges of consecutive inputs,
// [first[0], first[0] + count[0]) on slots 0.. and [first[1], first[1] + count[1]) after them.
struct Seeds {
  int first[2] = {0, 0};
  int count[2] = {0, 0};

  // Every input of [0, w) in one block (w <= SENS_MAX_WIDTH).
  SENS_HD static constexpr Seeds all(int w) {
    Seeds s;
    s.count[0] = w;
    return s;
  }
  SENS_HD constexpr int size() const { return count[0] + count[1]; }
  // The input seeded on slot s (s < size()).
  SENS_HD constexpr int input(int s) const { return s < count[0] ? first[0] + s : first[1] + (s - count[0]); }
  // The slot of input k, or -1 when k is not seeded here.
  SENS_HD constexpr int slot(int k) const {
    if (k >= first[0] && k < first[0] + count[0]) return k - first[0];
    if (k >= first[1] && k < first[1] + count[1]) return count[0] + (k - first[1]);
    return -1;
  }
};

// Number of evaluations of a blocked first- / second-order derivative over w inputs.
SENS_HD constexpr int first_order_blocks(int w) { return (w + SENS_MAX_WIDTH - 1) / SENS_MAX_WIDTH; }
SENS_HD constexpr int second_order_blocks(int w) {
  const int half = SENS_MAX_WIDTH / 2;
  const int nb = (w + half - 1) / half;
  return w <= SENS_MAX_WIDTH ? 1 : nb * (nb - 1) / 2;
}

// Block b (0 <= b < first_order_blocks(w)).
SENS_HD constexpr Seeds first_order_block(int w, int b) {
  Seeds s;
  s.first[0] = b * SENS_MAX_WIDTH;
  s.count[0] = w - s.first[0] < SENS_MAX_WIDTH ? w - s.first[0] : SENS_MAX_WIDTH;
  return s;
}

// Block b (0 <= b < second_order_blocks(w)): the pairs (i, j), i < j, of half-width blocks in
// lexicographic order.
SENS_HD constexpr Seeds second_order_block(int w, int b) {
  if (w <= SENS_MAX_WIDTH) return Seeds::all(w);
  const int half = SENS_MAX_WIDTH / 2;
  const int nb = (w + half - 1) / half;
  int i = 0;
  while (b >= nb - 1 - i) {
    b -= nb - 1 - i;
    ++i;
  }
  const int j = i + 1 + b;
  Seeds s;
  s.first[0] = i * half;
  s.count[0] = half;
  s.first[1] = j * half;
  s.count[1] = w - s.first[1] < half ? w - s.first[1] : half;
  return s;
}

// Scalar S for input value v on slot s (s < 0: a constant).
template <class S>
struct Seeding;
template <int W>
struct Seeding<Dual<W>> {
  SENS_HD static Dual<W> make(double v, int s) { return s < 0 ? Dual<W>(v) : Dual<W>::variable(v, s); }
};
template <int W>
struct Seeding<HyperDual<W>> {
  SENS_HD static HyperDual<W> make(double v, int s) { return s < 0 ? HyperDual<W>(v) : HyperDual<W>::variable(v, s); }
};

// out[k] = input k of z (k = first .. first + count - 1), seeded as `seeds` says: the scalars of
// one part (x0, u or parameters) of the input vector, which starts at input `first`.
template <class S>
SENS_HD inline void seed(const Seeds& seeds, const double* z, int first, int count, S* out) {
  for (int k = 0; k < count; ++k) out[k] = Seeding<S>::make(z[k], seeds.slot(first + k));
}

// The first derivatives of y[0..n) with respect to the seeded inputs:
// jac[i * ld + seeds.input(s)] = dy_i / dz_input(s). Other columns are left alone.
template <int W>
SENS_HD inline void scatter_first(const Seeds& seeds, const Dual<W>* y, int n, double* jac, int ld) {
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < seeds.size(); ++s) jac[i * ld + seeds.input(s)] = y[i].d[s];
}
template <int W>
SENS_HD inline void scatter_first(const Seeds& seeds, const HyperDual<W>* y, int n, double* jac, int ld) {
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < seeds.size(); ++s) jac[i * ld + seeds.input(s)] = y[i].g[s];
}

// The second derivatives of y[0..n) over the seeded inputs, both triangles:
// hess[(i * w + k) * w + l] = d2 y_i / dz_k dz_l for k, l seeded.
template <int W>
SENS_HD inline void scatter_second(const Seeds& seeds, const HyperDual<W>* y, int n, double* hess, int w) {
  const int ns = seeds.size();
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < ns; ++s)
      for (int t = 0; t < ns; ++t)
        hess[(static_cast<long>(i) * w + seeds.input(s)) * w + seeds.input(t)] = y[i].hess(s, t);
}

}  // namespace diff
SENS_END_NAMESPACE
