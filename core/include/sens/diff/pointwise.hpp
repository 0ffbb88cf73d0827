// sens: derivatives of a map y = F(z) by every scheme the engine offers, in one place: dual
// numbers (exact first derivatives), vector hyper-dual numbers (exact first and second), the
// four-part hyper-dual numbers of the dual-number paper (one second derivative per evaluation),
// the complex step, and the central differences CD3/CD5/CD7. Host only.
//
// F is any callable f(const S* z, S* y) that is generic over the scalar S (z holds w inputs, y gets
// n outputs): a model's right-hand side at a point (the optimal-control Jacobian and Hessian, the
// variational equations' f_z and f_zz) or a whole propagation (the `dual`, `hyperdual`,
// `complex-step` and `finite-difference` backends). The schemes differ only in the scalar they
// evaluate F in and in how they seed and read it (seeds.hpp); F is written once.
//
// Layouts: jac[i * w + k] = dy_i / dz_k (n x w); hess[(i * w2 + k) * w2 + l] = d2y_i / dz_k dz_l
// over the first w2 inputs (n x w2 x w2, both triangles).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <sens/diff/seeds.hpp>
#include <sens/diff/stencils.hpp>
#include <sens/scalar/hyper_pair.hpp>
#include <sens/scalar_family.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace diff {

namespace detail {

// Storage for a few scalars: on the stack up to Inline of them, on the heap beyond (so that the
// pointwise derivatives of a right-hand side allocate nothing for the usual sizes).
template <class S, std::size_t Inline = 48>
class Scratch {
 public:
  explicit Scratch(std::size_t size) : m_size(size) {
    if (size > Inline) m_heap.resize(size);
  }
  S* data() { return m_size > Inline ? m_heap.data() : m_inline.data(); }

 private:
  std::size_t m_size;
  std::array<S, Inline> m_inline{};
  std::vector<S> m_heap;
};

}  // namespace detail

// y = F(z) and the Jacobian by dual numbers, in first_order_blocks(w) evaluations of F in
// Dual<W> (W <= SENS_MAX_WIDTH). y may be nullptr.
template <class F>
void dual_jacobian(F&& f, int w, int n, const double* z, double* y, double* jac) {
  for (int b = 0; b < first_order_blocks(w); ++b) {
    const Seeds seeds = first_order_block(w, b);
    dispatch_width(seeds.size(), [&](auto width) {
      constexpr int W = decltype(width)::value;
      detail::Scratch<Dual<W>> zs(static_cast<std::size_t>(w)), ys(static_cast<std::size_t>(n));
      seed(seeds, z, 0, w, zs.data());
      f(static_cast<const Dual<W>*>(zs.data()), ys.data());
      scatter_first(seeds, ys.data(), n, jac, w);
      if (y != nullptr && b == 0)
        for (int i = 0; i < n; ++i) y[i] = ys.data()[i].v;
    });
  }
}

// y = F(z), the Jacobian and the Hessian over all w inputs by vector hyper-dual numbers, in
// second_order_blocks(w) evaluations of F in HyperDual<W>. y may be nullptr; hess has n w^2 values.
template <class F>
void hyperdual_hessian(F&& f, int w, int n, const double* z, double* y, double* jac, double* hess) {
  for (int b = 0; b < second_order_blocks(w); ++b) {
    const Seeds seeds = second_order_block(w, b);
    dispatch_width(seeds.size(), [&](auto width) {
      constexpr int W = decltype(width)::value;
      detail::Scratch<HyperDual<W>> zs(static_cast<std::size_t>(w)), ys(static_cast<std::size_t>(n));
      seed(seeds, z, 0, w, zs.data());
      f(static_cast<const HyperDual<W>*>(zs.data()), ys.data());
      scatter_first(seeds, ys.data(), n, jac, w);
      scatter_second(seeds, ys.data(), n, hess, w);
      if (y != nullptr && b == 0)
        for (int i = 0; i < n; ++i) y[i] = ys.data()[i].v;
    });
  }
}

// The first and (order 2) second derivatives by the four-part hyper-dual numbers of the
// dual-number paper (Eq. 23-32): one evaluation of F in HyperPair per input k (eps1 = eps2 on z_k:
// dy/dz_k, and d2y/dz_k^2 for k < w2) and, at order 2, one per pair k < l < w2 (eps1 on z_k, eps2
// on z_l: d2y/dz_k dz_l). y may be nullptr; hess (order 2) has n w2^2 values.
template <class F>
void hyperpair_derivatives(F&& f, int w, int n, const double* z, int order, int w2, double* y, double* jac,
                           double* hess) {
  detail::Scratch<HyperPair> zs(static_cast<std::size_t>(w)), ys(static_cast<std::size_t>(n));
  auto run = [&](int k, int l) {
    for (int i = 0; i < w; ++i) zs.data()[i] = HyperPair::variable(z[i], i == k, i == l);
    f(static_cast<const HyperPair*>(zs.data()), ys.data());
  };
  for (int k = 0; k < w; ++k) {
    run(k, k);
    const HyperPair* r = ys.data();
    for (int i = 0; i < n; ++i) {
      jac[i * w + k] = r[i].e1;
      if (order == 2 && k < w2) hess[(static_cast<std::size_t>(i) * w2 + k) * w2 + k] = r[i].e12;
    }
    if (y != nullptr && k == 0)
      for (int i = 0; i < n; ++i) y[i] = r[i].v;
  }
  if (order < 2) return;
  for (int k = 0; k < w2; ++k) {
    for (int l = k + 1; l < w2; ++l) {
      run(k, l);
      for (int i = 0; i < n; ++i) {
        const double v = ys.data()[i].e12;
        hess[(static_cast<std::size_t>(i) * w2 + k) * w2 + l] = v;
        hess[(static_cast<std::size_t>(i) * w2 + l) * w2 + k] = v;
      }
    }
  }
}

// The Jacobian by the complex step, one evaluation of F in std::complex<double> per input:
// dy/dz_k = Im F(z + i h_k e_k) / h_k, without subtractive cancellation (h_k = steps[k], e.g.
// 1e-30 scaled). y = Re F(z + i h_0 e_0) when y != nullptr.
template <class F>
void complex_step_jacobian(F&& f, int w, int n, const double* z, const double* steps, double* y, double* jac) {
  using C = std::complex<double>;
  detail::Scratch<C> zs(static_cast<std::size_t>(w)), ys(static_cast<std::size_t>(n));
  for (int k = 0; k < w; ++k) {
    for (int i = 0; i < w; ++i) zs.data()[i] = C(z[i], i == k ? steps[k] : 0.0);
    f(static_cast<const C*>(zs.data()), ys.data());
    for (int i = 0; i < n; ++i) jac[i * w + k] = ys.data()[i].imag() / steps[k];
    if (y != nullptr && k == 0)
      for (int i = 0; i < n; ++i) y[i] = ys.data()[i].real();
  }
}

// The Jacobian by a central stencil: column k from F(z + s h_k e_k), s = -r..r (s = 0 skipped:
// its first-derivative weight is 0). steps[k] = h_k (make them representable_step()s).
template <class F>
void central_jacobian(F&& f, const CentralStencil& st, int w, int n, const double* z, const double* steps,
                      double* jac) {
  std::vector<double> zp(z, z + w), yp(static_cast<std::size_t>(n));
  for (int k = 0; k < w; ++k) {
    for (int i = 0; i < n; ++i) jac[i * w + k] = 0.0;
    for (int s = -st.radius; s <= st.radius; ++s) {
      const double c = st.first[s + st.radius];
      if (c == 0.0) continue;
      zp[k] = z[k] + s * steps[k];
      f(static_cast<const double*>(zp.data()), yp.data());
      for (int i = 0; i < n; ++i) jac[i * w + k] += c * yp[i];
    }
    zp[k] = z[k];
    for (int i = 0; i < n; ++i) jac[i * w + k] /= st.first_div * steps[k];
  }
}

// The Jacobian by a central stencil with the step of each column chosen from the data, for maps
// whose higher derivatives are much larger than the classical step rules assume (a long
// propagation: the map's nonlinearity scale shrinks with its length, so eps^(1/(p+1)) |z_j| is far
// too large there). Column j is estimated at the steps h_k = h0[j] ratio^k, k = 0..candidates-1,
// and the estimate that agrees best with its neighbours is kept: the error of D(h) is truncation
// (falling as h^p) above the best step and rounding (growing as eps / h) below it, so the
// differences of successive estimates are smallest around it. chosen[j] gets the step kept.
// Cost: candidates times the evaluations of central_jacobian.
template <class F>
void central_jacobian_search(F&& f, const CentralStencil& st, int w, int n, const double* z, const double* h0,
                             int candidates, double ratio, double* jac, double* chosen) {
  const std::size_t un = static_cast<std::size_t>(n);
  std::vector<double> zp(z, z + w), yp(un), est(static_cast<std::size_t>(candidates) * un), steps(candidates);
  // max_i |a_i - b_i| / max_i |b_i|, NaN-propagating
  auto rel = [&](const double* a, const double* b) {
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < un; ++i) {
      const double d = std::fabs(a[i] - b[i]);
      if (!(d <= num)) num = d;
      den = std::max(den, std::fabs(b[i]));
    }
    return den > 0.0 ? num / den : num;
  };
  for (int k = 0; k < w; ++k) {
    for (int c = 0; c < candidates; ++c) {
      const double h = representable_step(z[k], h0[k] * std::pow(ratio, c));
      steps[c] = h;
      double* d = est.data() + c * un;
      std::fill(d, d + un, 0.0);
      for (int s = -st.radius; s <= st.radius; ++s) {
        const double cs = st.first[s + st.radius];
        if (cs == 0.0) continue;
        zp[k] = z[k] + s * h;
        f(static_cast<const double*>(zp.data()), yp.data());
        for (std::size_t i = 0; i < un; ++i) d[i] += cs * yp[i];
      }
      zp[k] = z[k];
      for (std::size_t i = 0; i < un; ++i) d[i] /= st.first_div * h;
    }
    int best = 0;
    double best_score = std::numeric_limits<double>::infinity();
    for (int c = 0; c < candidates; ++c) {
      double score = 0.0;
      if (c > 0) score = std::max(score, rel(est.data() + (c - 1) * un, est.data() + c * un));
      if (c + 1 < candidates) score = std::max(score, rel(est.data() + (c + 1) * un, est.data() + c * un));
      if (score < best_score) {
        best_score = score;
        best = c;
      }
    }
    for (std::size_t i = 0; i < un; ++i) jac[i * w + k] = est[best * un + i];
    if (chosen != nullptr) chosen[k] = steps[best];
  }
}

// The Hessian over the first w2 of the w inputs by a central stencil: d2y/dz_k^2 by the
// second-derivative weights, d2y/dz_k dz_l (k < l) by the product of two first-derivative
// stencils. y0 = F(z) (the centre of the pure stencils); steps as for central_jacobian.
template <class F>
void central_hessian(F&& f, const CentralStencil& st, int w, int w2, int n, const double* z, const double* steps,
                     const double* y0, double* hess) {
  std::vector<double> zp(z, z + w), yp(static_cast<std::size_t>(n)), acc(static_cast<std::size_t>(n));
  auto at = [&](int i, int k, int l) -> double& { return hess[(static_cast<std::size_t>(i) * w2 + k) * w2 + l]; };
  for (int k = 0; k < w2; ++k) {
    const double hk = steps[k];
    std::fill(acc.begin(), acc.end(), 0.0);
    for (int s = -st.radius; s <= st.radius; ++s) {
      const double c = st.second[s + st.radius];
      if (s == 0) {
        for (int i = 0; i < n; ++i) acc[i] += c * y0[i];
        continue;
      }
      zp[k] = z[k] + s * hk;
      f(static_cast<const double*>(zp.data()), yp.data());
      for (int i = 0; i < n; ++i) acc[i] += c * yp[i];
    }
    zp[k] = z[k];
    for (int i = 0; i < n; ++i) at(i, k, k) = acc[i] / (st.second_div * hk * hk);
    for (int l = k + 1; l < w2; ++l) {
      const double hl = steps[l];
      std::fill(acc.begin(), acc.end(), 0.0);
      for (int a = -st.radius; a <= st.radius; ++a) {
        const double ca = st.first[a + st.radius];
        if (ca == 0.0) continue;
        for (int b = -st.radius; b <= st.radius; ++b) {
          const double cb = st.first[b + st.radius];
          if (cb == 0.0) continue;
          zp[k] = z[k] + a * hk;
          zp[l] = z[l] + b * hl;
          f(static_cast<const double*>(zp.data()), yp.data());
          for (int i = 0; i < n; ++i) acc[i] += ca * cb * yp[i];
        }
      }
      zp[k] = z[k];
      zp[l] = z[l];
      for (int i = 0; i < n; ++i) {
        const double v = acc[i] / (st.first_div * st.first_div * hk * hl);
        at(i, k, l) = v;
        at(i, l, k) = v;
      }
    }
  }
}

}  // namespace diff
SENS_END_NAMESPACE
