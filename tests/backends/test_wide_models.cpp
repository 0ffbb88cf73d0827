// Models wider than the scalar family: 12 and 42 states, beyond
// SENS_MAX_WIDTH = 8, propagate with every CPU backend at orders 1 and 2 (the derivative
// directions go in blocks, diff/seeds.hpp). The models are K independent copies of two_body started
// from the same state, so the answer is known from the 6-state model: the maps are block-diagonal,
// each diagonal block the 6-state result and the rest zero; for the exact backends bit for bit
// (identical copies take the single model's steps, and one direction's arithmetic does not depend
// on the others).
#include <gtest/gtest.h>

#include <ostream>
#include <sens/engine.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <string>
#include <vector>

#include "backend_cases.hpp"
#include "sens_test/compare.hpp"
#include "sens_test/reference_orbit.hpp"

namespace {

using namespace sens_test;

// K independent two-body problems about one body: x = (r1, v1, ..., rK, vK); p holds mu.
template <int K>
struct TwoBodyCopies {
  static constexpr bool host_clones = false;  // a test model: no per-CPU copies (config.hpp)
  static constexpr const char* name = "two_body_copies";
  static constexpr int state_dim = 6 * K;
  static constexpr int param_count = 1;
  static constexpr sens::ParamSpec params[param_count] = {
      {"mu", 398600.4418, "km^3/s^2", "gravitational parameter", sens::positive}};
  template <class T, class P>
  static void rhs(double t, const T* x, const T* u, const P* p, T* dxdt) {
    for (int k = 0; k < K; ++k) sens::models::TwoBody::rhs(t, x + 6 * k, u, p, dxdt + 6 * k);
  }
};

sens::Problem problem(int copies, int order, double tf) {
  sens::Problem p;
  const Vec one = seed_state();
  for (int k = 0; k < copies; ++k) p.x0.insert(p.x0.end(), one.begin(), one.end());
  p.tf = tf;
  p.order = order;
  p.integrator.rtol = p.integrator.atol = 1e-12;
  return p;
}

// Counts the entries of the K-copy result `wide` that are not the 6-state result `one` on the
// diagonal blocks and zero elsewhere, exactly (tol = 0) or to a relative tolerance of the largest
// entry of `one`'s block.
long wrong_entries(const sens::Result& wide, const sens::Result& one, int order, double tol) {
  const int n = one.n, N = wide.n, K = N / n;
  auto off = [&](double got, double want, double scale) { return std::abs(got - want) > tol * scale; };
  const double stm_scale = max_abs(one.stm), stt_scale = order == 2 ? max_abs(one.stt) : 0.0;
  long wrong = 0;
  for (int c = 0; c < K; ++c)
    for (int i = 0; i < n; ++i) {
      const int I = c * n + i;
      wrong += off(wide.xf[I], one.xf[i], max_abs(one.xf));
      for (int J = 0; J < N; ++J) {
        const bool same_block = J / n == c;
        wrong += off(wide.stm[I * N + J], same_block ? one.stm[i * n + J % n] : 0.0, stm_scale);
        if (order < 2) continue;
        for (int L = 0; L < N; ++L) {
          const bool diagonal = same_block && L / n == c;
          const double want = diagonal ? one.stt[(i * n + J % n) * n + L % n] : 0.0;
          wrong += off(wide.stt[(static_cast<std::size_t>(I) * N + J) * N + L], want, stt_scale);
        }
      }
    }
  return wrong;
}

struct WideCase {
  std::string backend;
  int copies, order;
  double tol;  // 0: bit for bit
};

void PrintTo(const WideCase& c, std::ostream* os) {
  *os << c.backend << ", " << 6 * c.copies << " states, order " << c.order << ", tolerance " << c.tol;
}

class WideModel : public ::testing::TestWithParam<WideCase> {};

TEST_P(WideModel, IsTheSixStateResultOnEachDiagonalBlockAndZeroElsewhere) {
  const WideCase c = GetParam();
  static const sens::ModelDynamics<TwoBodyCopies<2>> twelve;
  static const sens::ModelDynamics<TwoBodyCopies<7>> forty_two;
  const sens::Dynamics& wide = c.copies == 2 ? static_cast<const sens::Dynamics&>(twelve) : forty_two;
  ASSERT_EQ(wide.state_dim(), 6 * c.copies);
  // A quarter of a revolution for 42 states at order 2 (a 42^3 STT), else one revolution.
  const double tf = (c.copies == 7 && c.order == 2 ? 0.25 : 1.0) * seed_period();
  const sens::SensitivityBackend& b = backend_of(c.backend);
  const sens::Result one = sens::propagate(dynamics_of("two_body"), b, problem(1, c.order, tf));
  const sens::Result r = sens::propagate(wide, b, problem(c.copies, c.order, tf));
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.stm.size(), static_cast<std::size_t>(wide.state_dim() * wide.state_dim()));
  ASSERT_EQ(r.stt.size(), c.order == 2 ? r.stm.size() * static_cast<std::size_t>(wide.state_dim()) : 0u);
  EXPECT_TRUE(detail::all_finite(r.stm) && detail::all_finite(r.stt));
  EXPECT_EQ(wrong_entries(r, one, c.order, c.tol), 0) << c.backend << " with " << wide.state_dim() << " states";
  EXPECT_EQ(r.steps, one.steps);
}

// Between backends: the exact ones agree on the 42-state STM to rounding.
TEST(WideModel, ExactBackendsAgreeOnFortyTwoStates) {
  const sens::ModelDynamics<TwoBodyCopies<7>> forty_two;
  const sens::Problem p = problem(7, 1, seed_period());
  const sens::Result ref = sens::propagate(forty_two, backend_of("variational"), p);
  for (const char* name : {"dual", "hyperdual"}) {
    const sens::Result r = sens::propagate(forty_two, backend_of(name), p);
    EXPECT_TRUE(near_rel(name, r.stm, ref.stm, 1e-12));
  }
}

std::string case_name(const ::testing::TestParamInfo<WideCase>& info) {
  std::string s = info.param.backend + "_n" + std::to_string(6 * info.param.copies);
  s += "_order";
  s += std::to_string(info.param.order);
  for (char& ch : s)
    if (ch == '-') ch = '_';
  return s;
}

// Exact backends bit for bit; the approximations to their own truncation error (the same one the
// 6-state run makes, so far below the agreement tolerance of test_backend_agreement.cpp).
INSTANTIATE_TEST_SUITE_P(Backends, WideModel,
                         ::testing::Values(WideCase{"variational", 2, 1, 0}, WideCase{"variational", 2, 2, 0},
                                           WideCase{"variational", 7, 1, 0}, WideCase{"variational", 7, 2, 0},
                                           WideCase{"dual", 2, 1, 0}, WideCase{"dual", 7, 1, 0},
                                           WideCase{"hyperdual", 2, 2, 0}, WideCase{"hyperdual", 7, 2, 0},
                                           WideCase{"complex-step", 2, 1, 1e-12}, WideCase{"complex-step", 7, 1, 1e-12},
                                           WideCase{"finite-difference", 2, 1, 1e-9},
                                           WideCase{"finite-difference", 7, 1, 1e-9},
                                           WideCase{"finite-difference", 2, 2, 1e-6}),
                         case_name);

}  // namespace
