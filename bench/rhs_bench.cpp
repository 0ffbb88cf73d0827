// sens benchmark: one call of a model's rhs in a derivative scalar, the unit of work of the STM
// (Dual<6>) and STT (HyperDual<6>) propagations.
//
// Each benchmark calls detail::model_rhs_cloned<M, S, double>, the function every model plugin
// compiles (model_adapter.hpp: per-CPU copies, everything inlined), on a state whose gradient and
// Hessian parts are all nonzero, as they are after the first step of a propagation. The input's
// value part moves by a rounding-sized amount each call (from the output), so that no call can be
// hoisted out of the loop. Rows: two_body, two_body_j2, cr3bp; Dual<6> and HyperDual<6>.
//
// What it is for: the layout and loop structure of Dual<N> / HyperDual<N> (dual.hpp,
// hyper_dual.hpp) decide most of the STM and STT time (docs/integrators.md); this isolates them from
// the integrator. Compare two builds interleaved, pinned to one core, e.g.
//   taskset -c 1 build/bin/sens_rhs_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <array>
#include <sens/model_adapter.hpp>
#include <sens/models/cr3bp.hpp>
#include <sens/models/two_body.hpp>
#include <sens/models/two_body_j2.hpp>
#include <sens/scalar/dual.hpp>
#include <sens/scalar/hyper_dual.hpp>

#include "bench_support.hpp"

namespace {

// The first-derivative part of either scalar (Dual<N>::d, HyperDual<N>::g).
template <int N>
double* first_derivatives(sens::Dual<N>& x) {
  return x.d;
}
template <int N>
double* first_derivatives(sens::HyperDual<N>& x) {
  return x.g;
}
template <class S>
constexpr bool kHasHessian = false;
template <int N>
constexpr bool kHasHessian<sens::HyperDual<N>> = true;

// The seed orbit's initial state (bench_support.hpp; km, km/s) for the two-body models; for cr3bp
// (normalised units) a state between the Earth and L1, off the plane.
template <class M>
std::array<double, 6> initial_state() {
  if constexpr (M::layout == sens::StateLayout::cartesian_mu) {
    const auto x = sens_bench::seed_state();
    return {x[0], x[1], x[2], x[3], x[4], x[5]};
  } else {
    return {0.83, 0.01, 0.02, 0.001, 0.12, 0.003};
  }
}

template <class M, class S>
void BM_rhs(benchmark::State& st) {
  constexpr int n = M::state_dim;
  static_assert(n == 6, "the rows are the 6-state models");
  std::array<double, M::param_count> p{};
  for (int i = 0; i < M::param_count; ++i) p[i] = M::params[i].default_value;
  const auto x0 = initial_state<M>();
  std::array<S, n> x{}, dxdt{};
  for (int i = 0; i < n; ++i) {
    x[i] = S::variable(x0[i], i);
    // Nonzero derivative parts everywhere, of the size a propagated STM / STT has.
    for (int j = 0; j < n; ++j) first_derivatives(x[i])[j] += 1e-2 * (i - j + 0.5);
    if constexpr (kHasHessian<S>)
      for (int k = 0; k < S::hess_size; ++k) x[i].h[k] = 1e-3 * (i + k + 1);
  }
  for (auto _ : st) {
    sens::detail::model_rhs_cloned<M, S, double>(0.0, x.data(), nullptr, p.data(), dxdt.data());
    benchmark::DoNotOptimize(dxdt.data());
    benchmark::ClobberMemory();
    x[0].v += 1e-30 * dxdt[3].v;  // a dependence of the next call on this one
  }
  st.SetItemsProcessed(st.iterations());
}

}  // namespace

BENCHMARK_TEMPLATE(BM_rhs, sens::models::TwoBody, sens::Dual<6>)->Name("two_body/Dual<6>");
BENCHMARK_TEMPLATE(BM_rhs, sens::models::TwoBody, sens::HyperDual<6>)->Name("two_body/HyperDual<6>");
BENCHMARK_TEMPLATE(BM_rhs, sens::models::TwoBodyJ2, sens::Dual<6>)->Name("two_body_j2/Dual<6>");
BENCHMARK_TEMPLATE(BM_rhs, sens::models::TwoBodyJ2, sens::HyperDual<6>)->Name("two_body_j2/HyperDual<6>");
BENCHMARK_TEMPLATE(BM_rhs, sens::models::Cr3bp, sens::Dual<6>)->Name("cr3bp/Dual<6>");
BENCHMARK_TEMPLATE(BM_rhs, sens::models::Cr3bp, sens::HyperDual<6>)->Name("cr3bp/HyperDual<6>");

BENCHMARK_MAIN();
