// `parallel` beyond the scalar family's width: state plus controls above
// SENS_MAX_WIDTH take the run-time-width path (per-step maps in blocks of derivative directions,
// the generic compose_map). Checked on models made of two independent copies of a model, whose
// maps are block-diagonal: each diagonal block must be the single model's result, the other
// blocks zero, and the whole agree with `dual` / `hyperdual` (blocked too) to rounding.
#include <gtest/gtest.h>

#include <sens/backends/dual.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/parallel.hpp>
#include <sens/backends/stepwise_host.hpp>
#include <sens/engine.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/orbit_raising.hpp>
#include <sens/models/two_body.hpp>
#include <string>
#include <vector>

#include "cases.hpp"
#include "sens_test/owned_backend.hpp"

namespace {

using namespace sens_test;

// Two independent copies of the two-body problem about the same body: x = (r1, v1, r2, v2),
// 12 states; p holds mu.
struct TwoBodyPair {
  static constexpr bool host_clones = false;  // a test model: no per-CPU copies (config.hpp)
  static constexpr const char* name = "two_body_pair";
  static constexpr const char* description = "two independent two-body problems (km, s)";
  static constexpr int state_dim = 12, control_dim = 0, param_count = 1;
  static constexpr sens::ParamSpec params[param_count] = {
      {"mu", 398600.4418, "km^3/s^2", "gravitational parameter", sens::positive}};
  static constexpr sens::StateLayout layout = sens::StateLayout::generic;
  template <class T>
  static void rhs(double t, const T* x, const T* u, const double* p, T* dxdt) {
    sens::models::TwoBody::rhs(t, x, u, p, dxdt);
    sens::models::TwoBody::rhs(t, x + 6, u, p, dxdt + 6);
  }
};

// Two copies of orbit raising, each with its own thrust angle: 8 states, 2 controls (w = 10).
struct OrbitRaisingPair {
  static constexpr bool host_clones = false;  // a test model: no per-CPU copies (config.hpp)
  static constexpr const char* name = "orbit_raising_pair";
  static constexpr const char* description = "two independent orbit-raising problems";
  static constexpr int state_dim = 8, control_dim = 2, param_count = 2;
  static constexpr sens::ParamSpec params[param_count] = {
      {"thrust", 0.01, "LU/TU^2", "thrust acceleration", sens::non_negative},
      {"mu", 1.0, "LU^3/TU^2", "gravitational parameter", sens::positive}};
  static constexpr sens::StateLayout layout = sens::StateLayout::generic;
  template <class T>
  static void rhs(double t, const T* x, const T* u, const double* p, T* dxdt) {
    sens::models::OrbitRaising::rhs(t, x, u, p, dxdt);
    sens::models::OrbitRaising::rhs(t, x + 4, u + 1, p, dxdt + 4);
  }
};

std::vector<double> twice(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> v(a);
  v.insert(v.end(), b.begin(), b.end());
  return v;
}

// The blocks of a pair's result: copy c's rows against copy d's columns (states, then controls).
struct Blocks {
  int n, m;  // of one copy
  const sens::Result& r;
  double stm(int c, int i, int d, int j) const { return r.stm[(c * n + i) * 2 * n + d * n + j]; }
  double dxf_du(int c, int i, int d, int j) const { return r.dxf_du[(c * n + i) * 2 * m + d * m + j]; }
  double stt(int c, int i, int d, int j, int e, int k) const {
    return r.stt[((c * n + i) * 2 * n + d * n + j) * 2 * n + e * n + k];
  }
};

// The pair's result `pair` holds `single` (the one-copy model's) on its diagonal blocks, bit for
// bit, and zeros elsewhere.
void expect_block_diagonal(const sens::Result& pair, const sens::Result& single, int order, const std::string& what) {
  const int n = single.n, m = single.m;
  ASSERT_EQ(pair.n, 2 * n);
  ASSERT_EQ(pair.stm.size(), static_cast<std::size_t>(4 * n * n));
  const Blocks b{n, m, pair};
  long wrong = 0;
  for (int c = 0; c < 2; ++c)
    for (int d = 0; d < 2; ++d)
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) wrong += b.stm(c, i, d, j) != (c == d ? single.stm[i * n + j] : 0.0);
        for (int j = 0; j < m; ++j) wrong += b.dxf_du(c, i, d, j) != (c == d ? single.dxf_du[i * m + j] : 0.0);
        if (order == 2)
          for (int e = 0; e < 2; ++e)
            for (int j = 0; j < n; ++j)
              for (int k = 0; k < n; ++k)
                wrong += b.stt(c, i, d, j, e, k) != (c == d && d == e ? single.stt[(i * n + j) * n + k] : 0.0);
      }
  EXPECT_EQ(wrong, 0) << what << ": entries that are not the single model's block (or zero off the diagonal)";
  EXPECT_EQ(pair.xf, twice(single.xf, single.xf)) << what;
  EXPECT_EQ(pair.steps, single.steps) << what;
}

// Two identical copies take the single model's steps exactly (the error norm is the same max),
// and a derivative direction's arithmetic does not depend on the other directions (seeds.hpp):
// the pair's blocks are the single model's result, bit for bit.
TEST(ParallelWide, TwelveStatesOfTwoIdenticalTwoBodyProblemsAreTheSixStateResultBlockForBlock) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const Case c = all_cases()[0];
  const sens::ModelDynamics<TwoBodyPair> pair;
  for (int order : {1, 2}) {
    for (const std::map<std::string, std::string>& options :
         {std::map<std::string, std::string>{},
          {{"threads", "3"}, {"nsub", "37"}, {"reduce", "sequential"}},
          {{"threads", "2"}, {"nsub", "16"}, {"reduce", "tree"}}}) {
      auto p = problem_for(c, order);
      p.options = options;
      const auto single = sens::propagate(*c.dynamics, par, p);
      p.x0 = twice(c.x0, c.x0);
      const auto r = sens::propagate(pair, par, p);
      expect_block_diagonal(r, single, order, "order " + std::to_string(order));
      EXPECT_NE(r.diagnostics.back().find("run-time width 12"), std::string::npos) << r.diagnostics.back();
    }
  }
}

// Two different orbits (the seed orbit and a near-circular one): the pair takes other steps than
// either alone, so the comparison is with the blocked `dual` / `hyperdual` on the pair itself.
TEST(ParallelWide, TwelveStatesAgreeWithDualAndHyperdual) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const sens::ModelDynamics<TwoBodyPair> pair;
  const std::vector<double> circular = {7000.0, 0.0, 0.0, 0.0, 7.2, 1.5};
  for (int order : {1, 2}) {
    sens::Problem p;
    p.x0 = twice(seed_state(), circular);
    p.tf = 3 * seed_period();
    p.order = order;
    p.integrator.rtol = p.integrator.atol = 1e-13;
    const auto ref = sens::propagate(pair, forward_mode_backend(order), p);
    for (const char* reduce : {"chunked", "sequential", "tree"}) {
      p.options = {{"threads", "3"}, {"nsub", "23"}, {"reduce", reduce}};
      const auto r = sens::propagate(pair, par, p);
      expect_same(r, ref, 1e-11, std::string("order ") + std::to_string(order) + " reduce " + reduce);
      EXPECT_EQ(r.xf, ref.xf);
      const Blocks b{6, 0, r};
      long off = 0;
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) off += b.stm(0, i, 1, j) != 0.0 || b.stm(1, i, 0, j) != 0.0;
      EXPECT_EQ(off, 0) << "the copies are independent";
    }
  }
}

// w = 10 with controls: two copies of orbit raising (n = 8, m = 2). The identical pair is the
// single model's result block for block (dxf/du included); a pair with different thrust angles
// agrees with `dual` / `hyperdual`.
TEST(ParallelWide, TenDimensionsWithControls) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const Case c = all_cases()[3];  // orbit_raising
  ASSERT_EQ(c.name, "orbit_raising");
  const sens::ModelDynamics<OrbitRaisingPair> pair;
  for (int order : {1, 2}) {
    auto p = problem_for(c, order);
    p.options = {{"threads", "3"}, {"nsub", "16"}};
    const auto single = sens::propagate(*c.dynamics, par, p);
    p.x0 = twice(c.x0, c.x0);
    p.u = twice(c.u, c.u);
    expect_block_diagonal(sens::propagate(pair, par, p), single, order, "order " + std::to_string(order));

    p.u = {0.3, -0.2};
    p.x0 = twice(c.x0, {1.1, 0.5, 0.02, 0.95});
    p.options = {};
    const auto ref = sens::propagate(pair, forward_mode_backend(order), p);
    for (const char* reduce : {"chunked", "tree"}) {
      p.options = {{"threads", "3"}, {"nsub", "23"}, {"reduce", reduce}};
      expect_same(sens::propagate(pair, par, p), ref, 1e-11,
                  std::string("different angles, order ") + std::to_string(order) + " reduce " + reduce);
    }
  }
}

// The run-time-width step map equals the fixed-width one bit for bit where both apply (one
// evaluation on Dual<8> / HyperDual<8> with w <= 8 directions seeded, against Dual<w>): the
// property the block equality above rests on. With either integration method; the two methods'
// maps of the same step differ.
TEST(ParallelWide, RuntimeWidthStepMapIsTheFixedWidthOneBitForBit) {
  for (const auto& c : all_cases()) {
    const int n = c.dynamics->state_dim(), w = n + c.dynamics->control_dim();
    const std::vector<double> params = sens::default_parameters(*c.dynamics);
    for (int order : {1, 2}) {
      std::vector<double> previous;
      for (sens::Method method : sens::all_methods) {
        sens::stepwise::RuntimeWidthStepMap any(*c.dynamics, order, method);
        std::vector<double> a(sens::map_size(w, order)), b(a.size()), xa(n), xb(n);
        const double h = c.tof / 50;
        any(0.1, h, c.x0.data(), c.u.data(), params.data(), a.data(), xa.data());
        sens::dispatch_width(w, [&](auto W) {
          sens::stepwise::step_map_cpu<decltype(W)::value>(*c.dynamics, order, 0.1, h, c.x0.data(), c.u.data(),
                                                           params.data(), b.data(), xb.data(), method);
        });
        EXPECT_EQ(a, b) << c.name << " order " << order << " " << sens::to_string(method);
        EXPECT_EQ(xa, xb) << c.name << " order " << order << " " << sens::to_string(method);
        EXPECT_NE(a, previous) << c.name << " order " << order;
        previous = a;
      }
    }
  }
}

}  // namespace
