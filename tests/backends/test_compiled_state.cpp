// The model's compiled state integration (Dynamics::integrate_compiled, model_adapter.hpp): the
// integrator instantiated where the model is compiled, with its rhs inlined. It must be the
// generic driver (integrate_adaptive over Dynamics::rhs) to the bit: the same final state, the same
// accepted steps (t_j, h_j) in the observer, the same stats and outcomes, on every model and
// method; and the backends' double-state runs must go through it (and fall back to rhs() for a
// Dynamics without it, with the same result).
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <sens/backend_support.hpp>
#include <string>
#include <vector>

#include "backend_cases.hpp"

namespace {

using namespace sens_test;

struct Trace {
  sens::IntegrationStats stats;
  Vec x;
  std::vector<double> t, h;  // the accepted steps the observer heard of
  bool provided = true;      // integrate_compiled returned true
};

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// The generic driver: integrate_adaptive over the virtual rhs(), the path every scalar but the
// compiled double takes. stop_after > 0: the observer returns false at that accepted step.
Trace generic(const sens::Dynamics& d, Vec x, const Vec& u, const Vec& p, double t0, double tf,
              const sens::IntegratorOptions& opt, long stop_after = 0) {
  Trace r;
  sens::BoundRhs<double> f{d, u.empty() ? nullptr : u.data(), p.data()};
  sens::IntegratorWorkspace<double> ws(d.state_dim());
  auto obs = [&](double tj, double hj, const double*, const double*) {
    r.t.push_back(tj);
    r.h.push_back(hj);
    return stop_after == 0 || static_cast<long>(r.t.size()) < stop_after;
  };
  r.stats = sens::integrate_adaptive(f, d.state_dim(), d.state_dim(), t0, tf, x.data(), opt, ws, obs);
  r.x = x;
  return r;
}

struct Recording {
  Trace* run;
  long stop_after;
};

Trace compiled(const sens::Dynamics& d, Vec x, const Vec& u, const Vec& p, double t0, double tf,
               const sens::IntegratorOptions& opt, long stop_after = 0) {
  Trace r;
  Recording rec{&r, stop_after};
  const sens::StepObserver obs{[](void* ctx, double tj, double hj, const double*, const double*) {
                                 auto* c = static_cast<Recording*>(ctx);
                                 c->run->t.push_back(tj);
                                 c->run->h.push_back(hj);
                                 return c->stop_after == 0 || static_cast<long>(c->run->t.size()) < c->stop_after;
                               },
                               &rec};
  r.provided = d.integrate_compiled(t0, tf, x.data(), u.empty() ? nullptr : u.data(), p.data(), opt, obs, r.stats);
  r.x = x;
  return r;
}

void expect_same(const Trace& a, const Trace& b, const std::string& what) {
  EXPECT_TRUE(b.provided) << what;
  EXPECT_EQ(a.stats.status, b.stats.status) << what;
  EXPECT_EQ(a.stats.steps, b.stats.steps) << what;
  EXPECT_EQ(a.stats.rejected_steps, b.stats.rejected_steps) << what;
  EXPECT_EQ(a.stats.rhs_evaluations, b.stats.rhs_evaluations) << what;
  EXPECT_EQ(a.stats.t_end, b.stats.t_end) << what;
  EXPECT_EQ(a.stats.last_step, b.stats.last_step) << what;
  EXPECT_TRUE(same_bits(a.x, b.x)) << what << ": the final states differ";
  EXPECT_TRUE(same_bits(a.t, b.t) && same_bits(a.h, b.h)) << what << ": the accepted steps differ";
}

TEST(CompiledState, EveryModelAndMethodGivesTheBitsOfTheGenericDriver) {
  for (const std::string& name : model_names()) {
    const ModelCase mc = model_case(name);
    const Vec p = sens::default_parameters(*mc.dynamics);
    for (sens::Method m : sens::all_methods) {
      for (bool compensated : {true, false}) {
        sens::IntegratorOptions opt;
        opt.rtol = opt.atol = mc.tol;
        opt.method = m;
        opt.compensated = compensated;
        const std::string what = name + " " + sens::to_string(m) + (compensated ? "" : " plain update");
        const Trace a = generic(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, opt);
        ASSERT_EQ(a.stats.status, sens::IntegrationStatus::success) << what;
        ASSERT_GT(a.stats.steps, 10) << what;
        expect_same(a, compiled(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, opt), what);
      }
    }
  }
}

TEST(CompiledState, BackwardsLooseAndCappedRunsToo) {
  const ModelCase mc = model_case("two_body");
  const Vec p = sens::default_parameters(*mc.dynamics);
  sens::IntegratorOptions loose;
  loose.rtol = 1e-6;
  loose.atol = 1e-9;
  sens::IntegratorOptions capped;
  capped.max_step = 30.0;
  capped.initial_step = 1.0;
  capped.safety = 0.8;
  capped.fac_max = 2.0;
  for (const auto& [what, opt] : {std::pair{"loose", loose}, std::pair{"capped", capped}}) {
    expect_same(generic(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, opt),
                compiled(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, opt), what);
    expect_same(generic(*mc.dynamics, mc.x0, mc.u, p, 100.0, 100.0 - mc.tf, opt),
                compiled(*mc.dynamics, mc.x0, mc.u, p, 100.0, 100.0 - mc.tf, opt), std::string(what) + " backwards");
  }
}

TEST(CompiledState, TheOutcomesOfTheGenericDriver) {
  const ModelCase mc = model_case("two_body");
  const Vec p = sens::default_parameters(*mc.dynamics);
  sens::IntegratorOptions opt;
  {  // too many steps
    sens::IntegratorOptions o = opt;
    o.max_steps = 40;
    const Trace a = generic(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, o);
    EXPECT_EQ(a.stats.status, sens::IntegrationStatus::too_many_steps);
    expect_same(a, compiled(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, o), "max_steps");
  }
  {  // the observer stops it
    const Trace a = generic(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, opt, 7);
    EXPECT_EQ(a.stats.status, sens::IntegrationStatus::cancelled);
    EXPECT_EQ(a.stats.steps, 7);
    expect_same(a, compiled(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, opt, 7), "cancelled");
  }
  {  // a step-size floor no step can meet
    sens::IntegratorOptions o = opt;
    o.min_step = 1e6;
    const Trace a = generic(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, o);
    EXPECT_EQ(a.stats.status, sens::IntegrationStatus::step_size_underflow);
    expect_same(a, compiled(*mc.dynamics, mc.x0, mc.u, p, 0.0, mc.tf, o), "min_step");
  }
  {  // from the centre of attraction: the derivative is not finite at t0
    const Vec origin(6, 0.0);
    const Trace a = generic(*mc.dynamics, origin, mc.u, p, 0.0, mc.tf, opt);
    EXPECT_EQ(a.stats.status, sens::IntegrationStatus::non_finite);
    expect_same(a, compiled(*mc.dynamics, origin, mc.u, p, 0.0, mc.tf, opt), "non-finite at t0");
  }
  {  // a radial plunge into the centre: non-finite stages on the way
    const Vec plunge = {7000.0, 0.0, 0.0, -1.0, 0.0, 0.0};
    const Trace a = generic(*mc.dynamics, plunge, mc.u, p, 0.0, 1e5, opt);
    EXPECT_NE(a.stats.status, sens::IntegrationStatus::success);
    expect_same(a, compiled(*mc.dynamics, plunge, mc.u, p, 0.0, 1e5, opt), "plunge");
  }
  {  // nothing to do
    const Trace a = generic(*mc.dynamics, mc.x0, mc.u, p, 5.0, 5.0, opt);
    EXPECT_EQ(a.stats.steps, 0);
    expect_same(a, compiled(*mc.dynamics, mc.x0, mc.u, p, 5.0, 5.0, opt), "tf == t0");
  }
}

// A Dynamics that forwards to a model and counts its double rhs calls; with `compiled` it also
// forwards integrate_compiled (and counts those calls), without it it keeps Dynamics' default
// (`asked` counts the calls either way).
class Counting final : public sens::Dynamics {
 public:
  Counting(const sens::Dynamics& inner, bool compiled) : m_inner(inner), m_compiled(compiled) {}
  mutable long double_rhs_calls = 0, compiled_calls = 0, asked = 0;

  std::string_view name() const override { return m_inner.name(); }
  int state_dim() const override { return m_inner.state_dim(); }
  int control_dim() const override { return m_inner.control_dim(); }
  sens::StateLayout layout() const override { return m_inner.layout(); }
  std::string state_name(int i) const override { return m_inner.state_name(i); }
  std::string state_unit(int i) const override { return m_inner.state_unit(i); }
  std::string control_name(int j) const override { return m_inner.control_name(j); }
  std::string control_unit(int j) const override { return m_inner.control_unit(j); }
  bool parameter_derivatives() const override { return m_inner.parameter_derivatives(); }
  std::span<const sens::ParamSpec> parameter_specs() const override { return m_inner.parameter_specs(); }
  std::string_view device_source() const override { return {}; }
  std::string_view device_type_name() const override { return {}; }
  int output_dim() const override { return m_inner.output_dim(); }
  std::span<const char* const> output_names() const override { return m_inner.output_names(); }
  void rhs(double t, const double* x, const double* u, const double* p, double* dxdt) const override {
    ++double_rhs_calls;
    m_inner.rhs(t, x, u, p, dxdt);
  }
#define SENS_FORWARD(S) \
  void rhs(double t, const S* x, const S* u, const double* p, S* dxdt) const override { m_inner.rhs(t, x, u, p, dxdt); }
  SENS_FOR_EACH_DERIVATIVE_SCALAR(SENS_FORWARD)
#undef SENS_FORWARD
#define SENS_FORWARD_P(S) \
  void rhs(double t, const S* x, const S* u, const S* p, S* dxdt) const override { m_inner.rhs(t, x, u, p, dxdt); }
  SENS_FOR_EACH_DERIVATIVE_SCALAR(SENS_FORWARD_P)
#undef SENS_FORWARD_P
#define SENS_FORWARD_OUT(S)                                                              \
  void outputs(double t, const S* x, const S* u, const double* p, S* y) const override { \
    m_inner.outputs(t, x, u, p, y);                                                      \
  }
  SENS_FOR_EACH_SCALAR(SENS_FORWARD_OUT)
#undef SENS_FORWARD_OUT
  bool integrate_compiled(double t0, double tf, double* x, const double* u, const double* p,
                          const sens::IntegratorOptions& opt, sens::StepObserver obs,
                          sens::IntegrationStats& stats) const override {
    ++asked;
    if (!m_compiled) return Dynamics::integrate_compiled(t0, tf, x, u, p, opt, obs, stats);
    ++compiled_calls;
    return m_inner.integrate_compiled(t0, tf, x, u, p, opt, obs, stats);
  }

 private:
  const sens::Dynamics& m_inner;
  bool m_compiled;
};

// Every double-state run of a backend goes through the model's compiled integration: the state
// of `variational` at order 0, and the nominal and perturbed runs of `finite_difference` with an
// adaptive mesh (at least 1 + 2 x 6 runs of CD3 on two_body; more with its step-size search). A
// Dynamics without it gets the generic driver, with the same bits.
TEST(CompiledState, StateRunsOfTheBackendsGoThroughItAndFallBackWithoutIt) {
  struct Case {
    const char* backend;
    int order;
    Options options;
    long least_runs;
  };
  const std::vector<Case> cases = {{"variational", 0, {}, 1},
                                   {"finite-difference", 1, {{"stencil", "3"}, {"mesh", "adaptive"}}, 13}};
  for (const std::string& name : {std::string("two_body"), std::string("shuttle_reentry")}) {
    const ModelCase mc = model_case(name);
    for (const Case& k : cases) {
      const std::string what = name + " " + k.backend;
      const Counting with(*mc.dynamics, true), without(*mc.dynamics, false);
      sens::Problem pb;
      pb.x0 = mc.x0;
      pb.u = mc.u;
      pb.tf = mc.tf;
      pb.order = k.order;
      pb.integrator.rtol = pb.integrator.atol = mc.tol;
      pb.record_mesh = true;
      pb.options = k.options;
      const sens::Result a = sens::propagate(with, backend_of(k.backend), pb);
      const sens::Result b = sens::propagate(without, backend_of(k.backend), pb);
      const sens::Result c = sens::propagate(*mc.dynamics, backend_of(k.backend), pb);
      EXPECT_GE(with.compiled_calls, k.least_runs) << what;
      EXPECT_EQ(with.compiled_calls, without.asked) << what;
      EXPECT_EQ(with.double_rhs_calls, 0) << what << ": the compiled runs called the virtual rhs";
      EXPECT_EQ(without.double_rhs_calls, b.rhs_evaluations) << what;
      EXPECT_GT(b.rhs_evaluations, 0) << what;
      for (const sens::Result* r : {&a, &b})
        EXPECT_TRUE(same_bits(r->xf, c.xf) && same_bits(r->stm, c.stm) && same_bits(r->mesh_t, c.mesh_t) &&
                    same_bits(r->mesh_h, c.mesh_h) && r->steps == c.steps && r->rhs_evaluations == c.rhs_evaluations)
            << what;
    }
  }
}

}  // namespace
