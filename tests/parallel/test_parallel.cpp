// The `parallel` backend and the shared per-step maths (stepwise.hpp): agreement with the
// variational, dual and hyper-dual backends to rounding on every model, sub-trajectory
// boundaries, the tree product, and the value parts of the re-taken steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <sens/backends/dual.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/parallel.hpp>
#include <sens/backends/stepwise_host.hpp>
#include <sens/backends/variational.hpp>
#include <sens/engine.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens/model_adapter.hpp>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "cases.hpp"
#include "sens_test/compose_oracle.hpp"
#include "sens_test/owned_backend.hpp"
#include "sens_test/test_model.hpp"

namespace {

using namespace sens_test;

sens::Result run(const sens::SensitivityBackend& b, const Case& c, const sens::Problem& p) {
  return sens::propagate(*c.dynamics, b, p);
}

// `parallel` with `options` against `variational` and the forward-mode backend of the order (dual,
// hyper-dual) on every model, to `tol`, with the integration method `method`; its state is the
// state-only run's, bit for bit.
void expect_agreement_on_every_model(int order, const std::map<std::string, std::string>& options, double tol,
                                     sens::Method method = sens::Method::rk87) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const sens_test::OwnedBackend var{sens::backends::variational::create()};
  const std::string forward = order == 1 ? " vs dual" : " vs hyperdual";
  for (const auto& c : all_cases()) {
    auto p = problem_for(c, order);
    p.integrator.method = method;
    const auto rv = run(var, c, p), rf = run(forward_mode_backend(order), c, p);
    p.options = options;
    const auto rp = run(par, c, p);
    expect_same(rp, rv, tol, c.name + " vs variational");
    expect_same(rp, rf, tol, c.name + forward);
    EXPECT_EQ(rp.xf, rf.xf) << c.name << ": the state must be the state-only run's, bit for bit";
  }
}

TEST(Parallel, AgreesWithVariationalAndDualOnEveryModelOrder1) {
  expect_agreement_on_every_model(1, {{"nsub", "37"}, {"threads", "3"}}, 1e-12);
}

TEST(Parallel, AgreesWithVariationalAndHyperdualOnEveryModelOrder2) {
  expect_agreement_on_every_model(2, {{"nsub", "23"}, {"threads", "4"}}, 1e-11);
}

TEST(Parallel, Verner98AgreesWithVariationalDualAndHyperdualOnEveryModel) {
  expect_agreement_on_every_model(1, {{"nsub", "37"}, {"threads", "3"}}, 1e-12, sens::Method::verner98);
  expect_agreement_on_every_model(2, {{"nsub", "23"}, {"threads", "4"}}, 1e-11, sens::Method::verner98);
}

TEST(Parallel, SubTrajectoryBoundaries) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const sens_test::OwnedBackend dual{sens::backends::dual::create()};
  const Case c = all_cases()[0];
  auto p = problem_for(c, 1);
  const auto ref = run(dual, c, p);
  ASSERT_GT(ref.steps, 100);
  for (const std::string& nsub :
       std::vector<std::string>{"1", "2", "7", "64", std::to_string(ref.steps - 1), std::to_string(ref.steps),
                                std::to_string(ref.steps + 1), "100000000"}) {
    for (const std::string threads : {"2", "5"}) {
      for (const std::string chunk : {"1", "16", "5"}) {  // 5: chunks that do not divide the sub-trajectories
        p.options = {{"nsub", nsub}, {"threads", threads}, {"chunk", chunk}};
        expect_same(run(par, c, p), ref, 1e-12, "nsub " + nsub + " threads " + threads + " chunk " + chunk);
      }
    }
    p.options = {{"nsub", nsub}, {"threads", "3"}, {"reduce", "sequential"}};
    expect_same(run(par, c, p), ref, 1e-12, "nsub " + nsub + " reduce sequential");
  }
  // 64 * 64 sub-trajectories of one step complete many groups, and one partial group.
  p.options = {};
  p.tf = 12 * c.tof;
  const auto ref_long = run(dual, c, p);
  p.options = {{"nsub", "1"}, {"threads", "3"}};
  ASSERT_GT(ref_long.steps, 64 * 64 / 4);
  // 36 revolutions: the tree's big-by-big products cost accuracy (docs/gpu.md, "Accuracy").
  expect_same(run(par, c, p), ref_long, 2e-9, "many groups");
}

TEST(Parallel, HundredRevolutionsOfTheSeedOrbit) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const Case c = all_cases()[0];
  for (int order : {1, 2}) {
    auto p = problem_for(c, order, 1e-14);
    p.tf = 100 * seed_period();
    const auto ref = run(forward_mode_backend(order), c, p);
    p.options = {{"threads", "3"}};
    const auto rp = run(par, c, p);  // reduce=chunked, chunk 16
    p.options = {{"threads", "3"}, {"reduce", "sequential"}};
    const auto rs = run(par, c, p);
    p.options = {{"threads", "3"}, {"reduce", "tree"}};
    const auto rt = run(par, c, p);
    auto stt_diff = [&](const sens::Result& a) { return order == 2 ? max_rel_diff(a.stt, ref.stt) : 0.0; };
    std::cout << "[ 100 revs ] order " << order << " steps " << ref.steps << " chunked: stm "
              << max_rel_diff(rp.stm, ref.stm) << " stt " << stt_diff(rp) << "; sequential: stm "
              << max_rel_diff(rs.stm, ref.stm) << " stt " << stt_diff(rs) << "; tree: stm "
              << max_rel_diff(rt.stm, ref.stm) << " stt " << stt_diff(rt) << "\n";
    // Both are the same discrete map as `dual`, composed in another order: they differ by rounding,
    // which every step commits anew, so the bound is validate's, 16 eps per step (14218 steps:
    // 5.1e-11). Against a quad-precision product of the same map (bench/fold_accuracy.cpp) `dual`
    // itself is a few 1e-12 off, so no tighter bound holds for all of them. The balanced tree
    // loses three more digits on this orbit (8e-9, 1e-6).
    const double rounding = 16.0 * 2.220446049250313e-16 * static_cast<double>(ref.steps);
    expect_same(rs, ref, rounding, "100 revolutions, sequential, order " + std::to_string(order));
    expect_same(rp, ref, rounding, "100 revolutions, chunked, order " + std::to_string(order));
    expect_same(rt, ref, order == 1 ? 2e-8 : 5e-6, "100 revolutions, tree, order " + std::to_string(order));
  }
}

// Accuracy against physics rather than against another backend: the exact STM of a Hamiltonian
// flow is symplectic, Phi^T J Phi = J. RK8(7)13M's own defect is ~1e-14 per step; rounding adds
// to it. Prints the defect of `dual` and of the tree product after 100 revolutions.
double symplectic_defect(const std::vector<double>& phi) {
  const int n = 6;
  auto J = [](int a, int b) { return (a < 3 && b == a + 3) ? 1.0 : (a >= 3 && b == a - 3) ? -1.0 : 0.0; };
  if (phi.size() != static_cast<std::size_t>(n * n)) return INFINITY;
  double worst = 0;
  const double scale = max_abs(phi);  // NaN if phi is not finite, and then so is the defect
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double s = 0;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) s += phi[a * n + i] * J(a, b) * phi[b * n + j];
      worst = nan_max(worst, std::fabs(s - J(i, j)));
    }
  return worst / (scale * scale);
}

TEST(Parallel, StmIsAsSymplecticAsDual) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const sens_test::OwnedBackend dual{sens::backends::dual::create()};
  const Case c = all_cases()[0];
  auto p = problem_for(c, 1, 1e-14);
  p.tf = 100 * seed_period();
  const auto rd = run(dual, c, p);
  const auto rp = run(par, c, p);
  const double sd = symplectic_defect(rd.stm), sp = symplectic_defect(rp.stm);
  std::cout << "[ symplectic ] 100 revs: defect of dual " << sd << ", of parallel (sequential fold) " << sp << "\n";
  EXPECT_LE(sp, 100 * sd);  // both far below the integrator's own defect
}

TEST(Parallel, SingleStep) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const sens_test::OwnedBackend hyp{sens::backends::hyperdual::create()};
  const Case c = all_cases()[0];
  auto p = problem_for(c, 2);
  p.tf = 1.0;  // one step of 1 s
  p.integrator.initial_step = 1.0;
  const auto ref = run(hyp, c, p);
  ASSERT_EQ(ref.steps, 1);
  expect_same(run(par, c, p), ref, 1e-14, "single step");
}

TEST(Parallel, RefusesBadOptionsAndOrders) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const Case c = all_cases()[0];
  auto p = problem_for(c, 1);
  p.options = {{"nsub", "0"}};
  EXPECT_THROW((void)run(par, c, p), sens::Error);
  p.options = {{"bogus", "1"}};
  EXPECT_THROW((void)run(par, c, p), sens::Error);
}

// Backwards in time and from t0 != 0 (the tail hand-offs estimate the steps left from the mean
// signed step): the same results as `dual`, with the tail active (12 periods).
TEST(Parallel, BackwardsAndFromANonzeroStartTime) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const sens_test::OwnedBackend dual{sens::backends::dual::create()};
  const Case c = all_cases()[0];
  for (const auto& [t0, tf] : std::vector<std::pair<double, double>>{
           {0.0, -12 * c.tof}, {5000.0, 5000.0 + 12 * c.tof}, {1e4, 1e4 - 12 * c.tof}}) {
    auto p = problem_for(c, 1);
    p.t0 = t0;
    p.tf = tf;
    const auto ref = run(dual, c, p);
    ASSERT_GT(ref.steps, 2000);
    p.options = {{"threads", "3"}};
    expect_same(run(par, c, p), ref, 1e-11, "t0 " + std::to_string(t0) + " tf " + std::to_string(tf));
  }
}

// A harmonic oscillator whose right-hand side throws past t = 5: on the derivative scalars only
// (the workers' re-taken steps fail) or on double too (the integration itself fails).
template <bool InDouble>
struct ThrowsPastFive : GenericModel<2> {
  static constexpr const char* name = "throws_past_five";
  static constexpr const char* description = "x'' = -x, throws for t > 5";
  template <class T>
  static void rhs(double t, const T* x, const T* /*u*/, const double* /*p*/, T* dxdt) {
    if ((InDouble || !std::is_same_v<T, double>)&&t > 5.0) throw std::runtime_error("rhs refuses t > 5");
    dxdt[0] = x[1];
    dxdt[1] = -x[0];
  }
};

// A failure in a worker or in the integration ends the propagation with that error (no hang, no
// crash), in every reduction; the backend and its kept threads then work as before.
TEST(Parallel, AFailingRightHandSideEndsThePropagationWithItsError) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const sens::ModelDynamics<ThrowsPastFive<false>> in_workers;
  const sens::ModelDynamics<ThrowsPastFive<true>> in_integration;
  sens::Problem p;
  p.x0 = {1.0, 0.0};
  p.tf = 100.0;
  p.integrator.rtol = p.integrator.atol = 1e-12;
  for (int order : {1, 2}) {
    p.order = order;
    for (const char* reduce : {"chunked", "sequential", "tree"}) {
      for (const char* nsub : {"1", "16", "128"}) {
        p.options = {{"threads", "3"}, {"reduce", reduce}, {"nsub", nsub}};
        for (const sens::Dynamics* d :
             {static_cast<const sens::Dynamics*>(&in_workers), static_cast<const sens::Dynamics*>(&in_integration)}) {
          try {
            (void)sens::propagate(*d, par, p);
            ADD_FAILURE() << "no error, order " << order << " reduce " << reduce << " nsub " << nsub;
          } catch (const std::exception& e) {
            EXPECT_NE(std::string(e.what()).find("rhs refuses t > 5"), std::string::npos) << e.what();
          }
        }
      }
    }
  }
  const Case c = all_cases()[0];
  auto q = problem_for(c, 2);
  const sens_test::OwnedBackend hyp{sens::backends::hyperdual::create()};
  const auto ref = run(hyp, c, q);
  q.options = {{"threads", "3"}};
  expect_same(run(par, c, q), ref, 1e-11, "after the failures");
}

// Per-step maps of a recorded trajectory, through the same code the workers run.
struct Mesh {
  sens::stepwise::StepRecords rec;
  std::vector<double> xf;
};
Mesh record(const Case& c, double tof, bool compensated = true, sens::Method method = sens::Method::rk87) {
  Mesh m;
  const int n = c.dynamics->state_dim();
  m.rec.n = n;
  m.xf = c.x0;
  const std::vector<double> params = sens::default_parameters(*c.dynamics);
  struct F {
    const sens::Dynamics& d;
    const double* u;
    const double* p;
    void operator()(double t, const double* x, double* dx) const { d.rhs(t, x, u, p, dx); }
  } f{*c.dynamics, c.u.data(), params.data()};
  sens::IntegratorWorkspace<double> ws(n);
  sens::IntegratorOptions opt;
  opt.rtol = opt.atol = 1e-13;
  opt.compensated = compensated;
  opt.method = method;
  auto obs = [&](double t, double h, const double* x, const double*) { m.rec.push(t, h, x); };
  const auto st = sens::integrate_adaptive(f, n, n, 0.0, tof, m.xf.data(), opt, ws, obs);
  EXPECT_EQ(st.status, sens::IntegrationStatus::success);
  return m;
}

// The per-step maps re-take the state integration's steps with its own stage arithmetic: their
// value parts x_j + dx_j are the plain update's states bit for bit. The default (compensated)
// update adds the carried rounding error e_j (at most half an ulp of x_j, stepper.hpp) to each
// increment, so there x_j+1 and x_j + dx_j may differ by the rounding of x_j, never by more.
void expect_value_parts_reproduce_the_state_integration(sens::Method method) {
  constexpr double kEps = 2.220446049250313e-16;
  for (const auto& c : all_cases()) {
    for (bool compensated : {false, true}) {
      const Mesh m = record(c, c.tof, compensated, method);
      const int n = c.dynamics->state_dim(), w = n + c.dynamics->control_dim();
      for (int order : {1, 2}) {
        std::vector<double> map(sens::map_size(w, order)), xn(n);
        long mismatches = 0, beyond_rounding = 0;
        for (long j = 0; j < m.rec.size(); ++j) {
          sens::dispatch_width(w, [&](auto W) {
            sens::stepwise::step_map_cpu<decltype(W)::value>(
                *c.dynamics, order, m.rec.t[j], m.rec.h[j], m.rec.x.data() + j * n, c.u.data(),
                sens::default_parameters(*c.dynamics).data(), map.data(), xn.data(), method);
          });
          const double* next = j + 1 < m.rec.size() ? m.rec.x.data() + (j + 1) * n : m.xf.data();
          for (int i = 0; i < n; ++i) {
            mismatches += xn[i] != next[i];
            const double x_j = m.rec.x[j * n + i];
            beyond_rounding += std::fabs(xn[i] - next[i]) > kEps * std::max(std::fabs(x_j), std::fabs(next[i]));
          }
        }
        if (!compensated) {
          EXPECT_EQ(mismatches, 0) << c.name << " order " << order;
        }
        EXPECT_EQ(beyond_rounding, 0) << c.name << " order " << order << " compensated " << compensated;
      }
    }
  }
}

TEST(Stepwise, ValuePartsReproduceTheStateIntegrationBitForBit) {
  expect_value_parts_reproduce_the_state_integration(sens::Method::rk87);
}

TEST(Stepwise, Verner98ValuePartsReproduceTheStateIntegrationBitForBit) {
  expect_value_parts_reproduce_the_state_integration(sens::Method::verner98);
}

TEST(Stepwise, TreeProductEqualsSequentialProduct) {
  const Case c = all_cases()[0];
  const Mesh m = record(c, c.tof);
  const int n = 6;
  for (int order : {1, 2}) {
    std::vector<sens::SensitivityMap> maps;
    std::vector<double> flat;
    const int ms = sens::map_size(n, order);
    std::vector<double> buf(ms);
    for (long j = 0; j < m.rec.size(); ++j) {
      sens::stepwise::step_map_cpu<6>(*c.dynamics, order, m.rec.t[j], m.rec.h[j], m.rec.x.data() + j * n, nullptr,
                                      sens::default_parameters(*c.dynamics).data(), buf.data());
      flat.insert(flat.end(), buf.begin(), buf.end());
      sens::SensitivityMap sm = sens::SensitivityMap::identity(n, order);
      for (int q = 0; q < n * n; ++q) sm.phi[q] += buf[q];  // phi = I + D
      if (order == 2) std::copy(buf.begin() + n * n, buf.end(), sm.psi.begin());
      maps.push_back(sm);
    }
    const auto seq = sens::sequential_product(maps);
    const auto tree = sens::tree_product(maps);
    const auto counter = sens::stepwise::tree_reduce(n, order, flat.data(), static_cast<long>(maps.size()));
    std::vector<double> counter_phi(counter.begin(), counter.begin() + n * n);
    for (int i = 0; i < n; ++i) counter_phi[i * n + i] += 1.0;
    EXPECT_TRUE(near_rel("phi", tree.phi, seq.phi, 1e-12));
    EXPECT_TRUE(near_rel("phi", counter_phi, seq.phi, 1e-12));
    if (order == 2) {
      EXPECT_TRUE(near_rel("psi", tree.psi, seq.psi, 1e-12));
      EXPECT_TRUE(near_rel("psi", std::span<const double>(counter).subspan(n * n), seq.psi, 1e-12));
    }
    // A power-of-two count: the binary-counter tree has tree_product's shape.
    std::vector<sens::SensitivityMap> first64(maps.begin(), maps.begin() + 64);
    const auto t64 = sens::tree_product(first64);
    const auto c64 = sens::stepwise::tree_reduce(n, order, flat.data(), 64);
    std::vector<double> c64_phi(c64.begin(), c64.begin() + n * n);
    for (int i = 0; i < n; ++i) c64_phi[i * n + i] += 1.0;
    EXPECT_TRUE(near_rel("phi", c64_phi, t64.phi, 1e-14));
  }
}

// fold_range (the first level of reduce=chunked) is the sequential product of its maps, and a
// product of chunk products is the product of all of them.
TEST(Stepwise, ChunkFoldsComposeToTheSequentialProduct) {
  const Case c = all_cases()[0];
  const Mesh m = record(c, c.tof);
  const int n = 6;
  for (int order : {1, 2}) {
    const int ms = sens::map_size(n, order);
    std::vector<double> flat(static_cast<std::size_t>(m.rec.size()) * ms);
    std::vector<sens::SensitivityMap> maps;
    for (long j = 0; j < m.rec.size(); ++j) {
      double* buf = flat.data() + j * ms;
      sens::stepwise::step_map_cpu<6>(*c.dynamics, order, m.rec.t[j], m.rec.h[j], m.rec.x.data() + j * n, nullptr,
                                      sens::default_parameters(*c.dynamics).data(), buf);
      sens::SensitivityMap sm = sens::SensitivityMap::identity(n, order);
      for (int q = 0; q < n * n; ++q) sm.phi[q] += buf[q];
      if (order == 2) std::copy(buf + n * n, buf + ms, sm.psi.begin());
      maps.push_back(sm);
    }
    const auto seq = sens::sequential_product(maps);  // compose.hpp: phi form, an independent code path
    for (const long chunk : {1L, 7L, 16L, m.rec.size()}) {
      std::vector<double> acc(ms, 0.0), part(ms), tmp(ms), next(ms);
      for (long first = 0; first < m.rec.size(); first += chunk) {
        const long len = std::min(chunk, m.rec.size() - first);
        sens::fold_range(n, order, flat.data() + first * ms, len, part.data(), tmp.data());
        sens::compose_map(n, order, part.data(), acc.data(), next.data());
        acc.swap(next);
      }
      std::vector<double> phi(acc.begin(), acc.begin() + n * n);
      for (int i = 0; i < n; ++i) phi[i * n + i] += 1.0;
      EXPECT_TRUE(near_rel("phi", phi, seq.phi, 1e-12)) << "chunk " << chunk << " order " << order;
      if (order == 2) {
        EXPECT_TRUE(near_rel("psi", std::span<const double>(acc).subspan(n * n), seq.psi, 1e-12)) << "chunk " << chunk;
      }
    }
  }
}

// compose_map_fixed<W> (the host's product, loops reordered to vectorise) is compose_map (the
// GPU's entry functions) bit for bit, at every width and both orders, on maps with entries of
// mixed signs and magnitudes and a psi that is not symmetric.
template <int W>
void expect_fixed_compose_is_compose_map(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(-12.0, 3.0);
  for (int order : {1, 2}) {
    const int ms = sens::map_size(W, order);
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<double> a(ms), b(ms), ref(ms), fixed(ms);
      for (auto* m : {&a, &b})
        for (auto& x : *m) x = u(rng) * std::pow(10.0, e(rng));
      if (trial == 0) a[0] = -0.0;  // 0.0 + -0.0 is +0.0: the same start in both
      sens::compose_map(W, order, b.data(), a.data(), ref.data());
      sens::compose_map_fixed<W>(order, b.data(), a.data(), fixed.data());
      for (int q = 0; q < ms; ++q) {
        ASSERT_EQ(std::signbit(fixed[q]), std::signbit(ref[q])) << "W " << W << " order " << order << " entry " << q;
        ASSERT_EQ(fixed[q], ref[q]) << "W " << W << " order " << order << " entry " << q;
      }
    }
  }
}

TEST(Stepwise, FixedWidthComposeIsComposeMapBitForBit) {
  std::mt19937_64 rng(20261213);
  expect_fixed_compose_is_compose_map<1>(rng);
  expect_fixed_compose_is_compose_map<2>(rng);
  expect_fixed_compose_is_compose_map<3>(rng);
  expect_fixed_compose_is_compose_map<4>(rng);
  expect_fixed_compose_is_compose_map<5>(rng);
  expect_fixed_compose_is_compose_map<6>(rng);
  expect_fixed_compose_is_compose_map<7>(rng);
  expect_fixed_compose_is_compose_map<8>(rng);
}

// With its defaults (nsub 128, tail hand-offs of 16 near the end), `parallel` computes exactly the
// cuda backend's arithmetic: the per-step maps folded in chunks of 16 consecutive steps that start
// at multiples of 16, then the chunk maps folded in time order. Rebuilt here from the recorded
// mesh with fold_range and compose_map (the GPU's entry functions), the result must be the same
// bits; this is the CPU half of the device test Cuda.HundredRevolutionsOfTheSeedOrbit's
// bit-for-bit comparison, with the tail hand-offs active (12 periods, over 2000 steps).
void expect_default_chunks_are_the_gpu_arithmetic(sens::Method method) {
  const Case c = all_cases()[0];
  const double tof = 12 * c.tof;
  const Mesh m = record(c, tof, true, method);
  const int n = 6;
  const long steps = m.rec.size();
  ASSERT_GT(steps, method == sens::Method::rk87 ? 2000 : 1000);
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  for (int order : {1, 2}) {
    const int ms = sens::map_size(n, order);
    std::vector<double> flat(static_cast<std::size_t>(steps) * ms);
    for (long j = 0; j < steps; ++j)
      sens::stepwise::step_map_cpu<6>(*c.dynamics, order, m.rec.t[j], m.rec.h[j], m.rec.x.data() + j * n, nullptr,
                                      sens::default_parameters(*c.dynamics).data(), flat.data() + j * ms, nullptr,
                                      method);
    std::vector<double> acc(ms, 0.0), part(ms), tmp(ms), next(ms);
    for (long first = 0; first < steps; first += 16) {
      sens::fold_range(n, order, flat.data() + first * ms, std::min(16L, steps - first), part.data(), tmp.data());
      sens::compose_map(n, order, part.data(), acc.data(), next.data());
      acc.swap(next);
    }
    sens::Result ref;
    sens::stepwise::extract_result(n, 0, order, acc.data(), ref);
    auto p = problem_for(c, order);
    p.tf = tof;
    p.integrator.method = method;
    for (const std::string threads : {"2", "4"}) {
      p.options = {{"threads", threads}};
      const auto r = run(par, c, p);
      ASSERT_EQ(r.steps, steps);
      EXPECT_EQ(r.stm, ref.stm) << "order " << order << " threads " << threads;
      if (order == 2) {
        EXPECT_EQ(r.stt, ref.stt) << "threads " << threads;
      }
    }
    // The tail hand-offs are what keeps the chunks aligned to 16 near the end: with tail_nsub 24
    // the chunks there start elsewhere, the result differs in the last bits (and stays accurate).
    p.options = {{"threads", "3"}, {"tail_nsub", "24"}};
    const auto r24 = run(par, c, p);
    EXPECT_NE(r24.stm, ref.stm) << "order " << order;
    EXPECT_TRUE(near_rel("stm", r24.stm, ref.stm, 1e-12)) << "order " << order;
  }
}

TEST(Parallel, DefaultChunksAreTheGpuArithmeticBitForBit) {
  expect_default_chunks_are_the_gpu_arithmetic(sens::Method::rk87);
}

// The same with Verner 9(8): `parallel` re-takes the Verner steps (per-step maps of that tableau).
TEST(Parallel, Verner98DefaultChunksAreTheGpuArithmeticBitForBit) {
  expect_default_chunks_are_the_gpu_arithmetic(sens::Method::verner98);
}

TEST(Stepwise, ExtendedMapOfAControlledModelHasIdentityControlRows) {
  const Case c = all_cases()[3];  // orbit_raising, n = 4, m = 1
  const int n = 4, w = 5;
  std::vector<double> map(sens::map_size(w, 2));
  const double x[4] = {1.0, 0.1, 0.01, 1.0};
  sens::stepwise::step_map_cpu<5>(*c.dynamics, 2, 0.0, 0.05, x, c.u.data(),
                                  sens::default_parameters(*c.dynamics).data(), map.data());
  for (int j = 0; j < w; ++j) EXPECT_EQ(map[n * w + j], 0.0);  // D = phi - I: the row [0 1] of du/du
  for (int k = 0; k < w * w; ++k) EXPECT_EQ(map[w * w + n * w * w + k], 0.0);
  EXPECT_NE(map[0 * w + n], 0.0);  // dr/du over one step is not zero under thrust
}

}  // namespace
