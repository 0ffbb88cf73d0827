// The engine's edge: sens::validate / sens::propagate refuse bad problems with messages naming the
// value; integration failures are Error(integration) saying where; a zero time of flight is the
// identity; a negative one propagates backwards.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <sens/backend.hpp>
#include <sens/backends/complex_step.hpp>
#include <sens/backends/dual.hpp>
#include <sens/backends/finite_difference.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/variational.hpp>
#include <sens/engine.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/cr3bp.hpp>
#include <sens/models/two_body.hpp>
#include <sens/models/two_body_j2.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <string>
#include <thread>

#include "engine_test_support.hpp"
#include "sens_test/owned_backend.hpp"
#include "sens_test/test_model.hpp"

namespace {

using namespace sens;
using namespace sens::test;

constexpr double nan_v = std::numeric_limits<double>::quiet_NaN();
constexpr double inf_v = std::numeric_limits<double>::infinity();

// A new backend of the five linked in, by its plugin name ("complex-step" for the last).
std::unique_ptr<SensitivityBackend> create_cpu_backend(const std::string& name) {
  if (name == "variational") return backends::variational::create();
  if (name == "dual") return backends::dual::create();
  if (name == "hyperdual") return backends::hyperdual::create();
  if (name == "finite-difference") return backends::finite_difference::create();
  return backends::complex_step::create();
}

// y' = y^2, y(0) = 1: y = 1 / (1 - t) blows up at t = 1.
struct Blowup : sens_test::GenericModel<1> {
  static constexpr const char* name = "blowup";
  static constexpr const char* description = "y' = y^2";
  template <class T>
  static void rhs(double /*t*/, const T* x, const T* /*u*/, const double* /*p*/, T* dxdt) {
    dxdt[0] = x[0] * x[0];
  }
};

// y' = 1 for t < 0.5 and NaN after: the right-hand side cannot be evaluated beyond t = 0.5.
struct NanAfterHalf : sens_test::GenericModel<1> {
  static constexpr const char* name = "nan_after_half";
  static constexpr const char* description = "y' = 1, NaN for t > 0.5";
  template <class T>
  static void rhs(double t, const T* x, const T* /*u*/, const double* /*p*/, T* dxdt) {
    dxdt[0] = x[0] * 0.0 + (t > 0.5 ? std::numeric_limits<double>::quiet_NaN() : 1.0);
  }
};

// y' = NaN everywhere.
struct NanEverywhere : sens_test::GenericModel<2> {
  static constexpr const char* name = "nan_everywhere";
  static constexpr const char* description = "y' = NaN";
  template <class T>
  static void rhs(double /*t*/, const T* x, const T* /*u*/, const double* /*p*/, T* dxdt) {
    dxdt[0] = x[1];
    dxdt[1] = x[0] * std::numeric_limits<double>::quiet_NaN();
  }
};

// A backend that computes order 1 only and counts its calls (to see that validation comes first).
class FirstOrderOnly final : public SensitivityBackend {
 public:
  FirstOrderOnly() : SensitivityBackend({"first_order_only", "test stand-in", {1}, true, {}}) {}
  Result run(const Dynamics& d, const Problem& p) const override {
    ++calls;
    Result r;
    r.n = d.state_dim();
    r.order = p.order;
    r.xf = p.x0;
    r.stm.assign(static_cast<std::size_t>(r.n) * r.n, 0.0);
    for (int i = 0; i < r.n; ++i) r.stm[static_cast<std::size_t>(i) * r.n + i] = 1.0;
    return r;
  }
  mutable int calls = 0;
};

const sens::Dynamics& two_body() {
  static const sens::Dynamics& d = sens_in_tree::model("two_body");
  return d;
}
const sens_test::OwnedBackend variational{sens::backends::variational::create()};

constexpr double mu_earth = 398600.4418;

Problem leo_problem(double tof = 3000.0) {
  Problem p;
  p.x0 = {7000.0, 100.0, -50.0, 0.01, 7.5, 1.0};
  p.tf = tof;
  return p;
}

// Parses the time from "... at t = <number> ..." in an integration failure message.
double time_in(const std::string& message) {
  const auto at = message.find(" at t = ");
  if (at == std::string::npos) {
    ADD_FAILURE() << "no ' at t = ' in: " << message;
    return nan_v;
  }
  return std::stod(message.substr(at + 8));
}

// ---- validation ---------------------------------------------------------------------------------

TEST(EngineValidation, AcceptsAGoodProblem) { EXPECT_NO_THROW(validate(two_body(), variational, leo_problem())); }

TEST(EngineValidation, WrongStateLength) {
  Problem p = leo_problem();
  p.x0.pop_back();
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "model 'two_body' has a state of 6 components, but 5 were given");
  p.x0.assign(7, 1.0);
  expect_error([&] { (void)sens::propagate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "model 'two_body' has a state of 6 components, but 7 were given");
}

TEST(EngineValidation, ControlsForAModelWithout) {
  Problem p = leo_problem();
  p.u = {1.0};
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "model 'two_body' has no controls, but 1 control values were given");
}

TEST(EngineValidation, NonFiniteInitialState) {
  Problem p = leo_problem();
  p.x0[2] = nan_v;
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "initial state component 2 must be finite, but a value of nan was given");
  p.x0[2] = 0.0;
  p.x0[5] = -inf_v;
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "initial state component 5 must be finite, but a value of -inf was given");
}

TEST(EngineValidation, NonFiniteTimes) {
  Problem p = leo_problem();
  p.tf = inf_v;
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "tf must be finite, but a value of inf was given");
  p.tf = 1.0;
  p.t0 = nan_v;
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "t0 must be finite, but a value of nan was given");
}

// One rule for the tolerances (check_integrator_options): finite, >= 0, not both 0.
TEST(EngineValidation, ToleranceRule) {
  for (double bad : {-1e-10, nan_v, inf_v}) {
    Problem p = leo_problem();
    p.integrator.rtol = bad;
    expect_error(
        [&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
        fmt::format("rtol must be a finite number >= 0 (the relative tolerance), but a value of {} was given", bad));
    p = leo_problem();
    p.integrator.atol = bad;
    expect_error(
        [&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
        fmt::format("atol must be a finite number >= 0 (the absolute tolerance), but a value of {} was given", bad));
  }
  Problem p = leo_problem();
  p.integrator.rtol = p.integrator.atol = 0.0;
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "rtol and atol must not both be 0");
  // A pure relative and a pure absolute tolerance are allowed, and propagate.
  for (const auto& [rtol, atol] : {std::pair{1e-12, 0.0}, std::pair{0.0, 1e-9}}) {
    p = leo_problem();
    p.integrator.rtol = rtol;
    p.integrator.atol = atol;
    EXPECT_NO_THROW(validate(two_body(), variational, p));
    const sens::Result r = sens::propagate(two_body(), variational, p);
    EXPECT_TRUE(r.ok()) << r.message;
  }
  p = leo_problem();
  p.integrator.max_steps = 0;
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "max_steps must be at least 1, but a value of 0 was given");
}

TEST(EngineValidation, OrderOutOfRangeAndUnsupported) {
  Problem p = leo_problem();
  p.order = 3;
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "order must be 0, 1 or 2, but a value of 3 was given");
  p.order = -1;
  expect_error([&] { validate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "order must be 0, 1 or 2, but a value of -1 was given");
  const FirstOrderOnly first;
  for (int order : {0, 2}) {
    p.order = order;
    expect_error([&] { validate(two_body(), first, p); }, ErrorKind::unsupported,
                 fmt::format("backend 'first_order_only' does not compute order {}; it supports order 1", order));
  }
}

TEST(EngineValidation, PropagateValidatesBeforeCallingTheBackend) {
  const FirstOrderOnly first;
  Problem p = leo_problem();
  p.x0[0] = nan_v;
  EXPECT_THROW((void)sens::propagate(two_body(), first, p), Error);
  p = leo_problem();
  p.order = 2;
  EXPECT_THROW((void)sens::propagate(two_body(), first, p), Error);
  EXPECT_EQ(first.calls, 0);
  p.order = 1;
  const Result r = sens::propagate(two_body(), first, p);
  EXPECT_EQ(first.calls, 1);
  EXPECT_GE(r.seconds, 0.0);
}

TEST(EngineValidation, UnknownBackendOptionListsTheAcceptedOnes) {
  Problem p = leo_problem();
  p.options.emplace("bogus", "1");  // (not operator[] = "1": GCC 12 -Wrestrict misfires on it here)
  expect_error([&] { (void)sens::propagate(two_body(), variational, p); }, ErrorKind::not_found,
               "backend 'variational' has no option 'bogus'; its options are: rhs");
  const FirstOrderOnly first;
  expect_error([&] { OptionValues(first, p.options); }, ErrorKind::not_found,
               "backend 'first_order_only' has no option 'bogus'; its options are: (none)");
}

TEST(EngineValidation, BadOptionValues) {
  Problem p = leo_problem(10.0);
  p.options["rhs"] = "sideways";
  expect_error([&] { (void)sens::propagate(two_body(), variational, p); }, ErrorKind::invalid_input,
               "backend 'variational': option rhs must be one of directional|explicit, but 'sideways' was given");
  p.options["rhs"] = "explicit";
  EXPECT_NO_THROW((void)sens::propagate(two_body(), variational, p));

  const std::vector<OptionSpec> specs = {{"n", "3", "count"}, {"h", "1e-6", "step"}};
  const OptionValues defaults("b", specs, {});
  EXPECT_EQ(defaults.integer("n", 1, 10), 3);
  EXPECT_EQ(defaults.real("h", 0.0, 1.0), 1e-6);
  for (const char* bad : {"abc", "3.5", "", "11", "0", "99999999999999999999"}) {
    const OptionValues v("b", specs, {{"n", bad}});
    expect_error([&] { (void)v.integer("n", 1, 10); }, ErrorKind::invalid_input,
                 fmt::format("backend 'b': option n must be an integer in the [1, 10] range, but '{}' was given", bad));
  }
  // The library's one number rule (sens/parse.hpp), then the option's range.
  for (const char* bad : {"abc", "1e-6x", "nan", "inf", "0x1p-3"}) {
    const OptionValues v("b", specs, {{"h", bad}});
    expect_error([&] { (void)v.real("h", 0.0, 1.0); }, ErrorKind::invalid_input,
                 fmt::format("backend 'b': option h: '{}' is not a decimal number", bad));
  }
  const OptionValues empty("b", specs, {{"h", ""}});
  expect_error([&] { (void)empty.real("h", 0.0, 1.0); }, ErrorKind::invalid_input,
               "backend 'b': option h: expected a number, but an empty value was given");
  for (const char* bad : {"2", "-1e-3"}) {
    const OptionValues v("b", specs, {{"h", bad}});
    expect_error([&] { (void)v.real("h", 0.0, 1.0); }, ErrorKind::invalid_input,
                 fmt::format("backend 'b': option h must be in the [0, 1] range, but '{}' was given", bad));
  }
}

TEST(EngineValidation, BadParameter) {
  const sens::Dynamics& d = sens_in_tree::model("two_body");
  Problem p = leo_problem();
  expect_error([&] { set_parameter(p, d, "nu", 1.0); }, ErrorKind::not_found,
               "model 'two_body' has no parameter 'nu'; its parameters are: mu");
  expect_error([&] { set_parameter(p, d, "mu", nan_v); }, ErrorKind::invalid_input,
               "parameter 'mu' of model 'two_body' must be a finite number in the (0, inf) range, but a value of nan "
               "was given");
  expect_error([&] { set_parameter(p, d, "mu", -1.0); }, ErrorKind::invalid_input,
               "parameter 'mu' of model 'two_body' must be a finite number in the (0, inf) range, but a value of -1 "
               "was given");
  EXPECT_TRUE(p.params.empty());  // a refused value changes nothing
  EXPECT_EQ(parameter_values(d, p), (std::vector<double>{mu_earth}));
  set_parameter(p, d, "mu", 1.0);
  EXPECT_EQ(p.params, (std::vector<double>{1.0}));
  // validate() checks what the problem carries: the count and each range.
  p.params = {1.0, 2.0};
  expect_error([&] { validate(d, variational, p); }, ErrorKind::invalid_input,
               "model 'two_body' has 1 parameters, but 2 parameter values were given (leave them empty for the "
               "defaults)");
  p.params = {0.0};
  expect_error([&] { validate(d, variational, p); }, ErrorKind::invalid_input,
               "parameter 'mu' of model 'two_body' must be a finite number in the (0, inf) range, but a value of 0 "
               "was given");
}

TEST(EngineValidation, ParameterRangesAreTheModelsOwn) {
  const sens::Dynamics& cr3bp = sens_in_tree::model("cr3bp");
  Problem p;
  expect_error([&] { set_parameter(p, cr3bp, "mu", 2.0); }, ErrorKind::invalid_input,
               "parameter 'mu' of model 'cr3bp' must be a finite number in the (0, 0.5] range, but a value of 2 was "
               "given");
  EXPECT_NO_THROW(set_parameter(p, cr3bp, "mu", 0.5));
  const sens::Dynamics& j2 = sens_in_tree::model("two_body_j2");
  p = Problem{};
  expect_error([&] { set_parameter(p, j2, "radius", -6378.0); }, ErrorKind::invalid_input,
               "parameter 'radius' of model 'two_body_j2' must be a finite number in the (0, inf) range, but a value "
               "of -6378 was given");
  EXPECT_NO_THROW(set_parameter(p, j2, "j2", -1e-3));  // any finite value
  // A problem that carries another model's parameters is refused, not indexed out of range.
  expect_error([&] { set_parameter(p, cr3bp, "mu", 0.1); }, ErrorKind::invalid_input,
               "the problem carries 3 parameter values, but model 'cr3bp' has 1 parameters");
}

// One loaded model serves several threads at once: the parameters travel with each problem.
TEST(EngineThreads, OneModelObjectServesTwoThreadsWithDifferentParameters) {
  const sens::Dynamics& d = sens_in_tree::model("two_body");
  const auto dual = backends::dual::create();
  Problem a = leo_problem(6000.0), b = leo_problem(6000.0);
  set_parameter(a, d, "mu", mu_earth);
  set_parameter(b, d, "mu", 2.0 * mu_earth);
  const Result ra = sens::propagate(d, *dual, a), rb = sens::propagate(d, *dual, b);
  ASSERT_NE(ra.xf, rb.xf);  // the parameter matters
  std::atomic<int> mismatches{0};
  auto work = [&](const Problem& p, const Result& expected) {
    for (int k = 0; k < 20; ++k) {
      const Result r = sens::propagate(d, *dual, p);
      if (r.xf != expected.xf || r.stm != expected.stm) ++mismatches;
    }
  };
  std::thread ta(work, std::cref(a), std::cref(ra)), tb(work, std::cref(b), std::cref(rb));
  ta.join();
  tb.join();
  EXPECT_EQ(mismatches.load(), 0);
  // And the physics: doubling mu is the same motion at sqrt(2) times the speed, so propagating
  // (r, v sqrt(2)) for t / sqrt(2) under 2 mu lands where (r, v) lands after t under mu, at
  // sqrt(2) times the velocity.
  Problem scaled = a;
  scaled.params = {2.0 * mu_earth};
  for (int i = 3; i < 6; ++i) scaled.x0[i] *= std::sqrt(2.0);
  scaled.tf = a.tf / std::sqrt(2.0);
  const Result rs = sens::propagate(d, *dual, scaled);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rs.xf[i], ra.xf[i], 1e-8 * 7000.0);
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(rs.xf[i], std::sqrt(2.0) * ra.xf[i], 1e-8 * 7.5);
}

// ---- integration failures -----------------------------------------------------------------------

TEST(EngineIntegration, BlowupIsAStepSizeUnderflowNearTheSingularity) {
  const ModelDynamics<Blowup> d;
  for (int order : {0, 1, 2}) {
    Problem p;
    p.x0 = {1.0};
    p.tf = 2.0;
    p.order = order;
    const std::string msg =
        error_message([&] { sens::propagate(d, variational, p).throw_if_failed(); }, ErrorKind::integration);
    EXPECT_EQ(msg.rfind("variational: step-size underflow at t = ", 0), 0u) << msg;
    EXPECT_NE(msg.find("while integrating from 0 to 2"), std::string::npos) << msg;
    const double t = time_in(msg);
    EXPECT_GT(t, 0.99) << msg;
    EXPECT_LE(t, 1.0) << msg;
  }
}

TEST(EngineIntegration, NonFiniteRightHandSideSaysWhen) {
  const ModelDynamics<NanAfterHalf> d;
  Problem p;
  p.x0 = {0.0};
  p.tf = 2.0;
  p.order = 1;
  const std::string msg =
      error_message([&] { sens::propagate(d, variational, p).throw_if_failed(); }, ErrorKind::integration);
  EXPECT_EQ(
      msg.rfind("variational: the right-hand side or the sensitivities became non-finite (NaN or infinity) at t = ", 0),
      0u)
      << msg;
  EXPECT_NEAR(time_in(msg), 0.5, 1e-6) << msg;

  const ModelDynamics<NanEverywhere> nan_model;
  Problem q;
  q.x0 = {1.0, 0.0};
  q.t0 = 3.0;
  q.tf = 5.0;
  for (int order : {0, 1, 2}) {
    q.order = order;
    expect_error([&] { sens::propagate(nan_model, variational, q).throw_if_failed(); }, ErrorKind::integration,
                 "variational: the right-hand side or the sensitivities became non-finite (NaN or infinity) at t = 3 "
                 "while integrating "
                 "from 3 to 5");
  }
}

TEST(EngineIntegration, TooManySteps) {
  Problem p = leo_problem(86400.0);
  p.integrator.max_steps = 10;
  const std::string msg =
      error_message([&] { sens::propagate(two_body(), variational, p).throw_if_failed(); }, ErrorKind::integration);
  EXPECT_EQ(msg.rfind("variational: too many steps (", 0), 0u) << msg;
  EXPECT_NE(msg.find("while integrating from 0 to 86400"), std::string::npos) << msg;
  // "(A accepted, R rejected)" with A + R == max_steps.
  long accepted = -1, rejected = -1;
  ASSERT_EQ(std::sscanf(msg.c_str(), "variational: too many steps (%ld accepted, %ld rejected)", &accepted, &rejected),
            2)
      << msg;
  EXPECT_EQ(accepted + rejected, 10);
  const double t = time_in(msg);
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 86400.0);
}

TEST(EngineIntegration, FreeFallIntoTheCentreFails) {
  // Radial fall from rest: reaches r = 0 at t = pi/2 sqrt(r0^3 / (2 mu)).
  Problem p;
  p.x0 = {7000.0, 0, 0, 0, 0, 0};
  p.tf = 3000.0;
  const double t_hit = std::numbers::pi / 2.0 * std::sqrt(7000.0 * 7000.0 * 7000.0 / (2.0 * mu_earth));
  const std::string msg =
      error_message([&] { sens::propagate(two_body(), variational, p).throw_if_failed(); }, ErrorKind::integration);
  EXPECT_EQ(msg.rfind("variational: ", 0), 0u) << msg;
  EXPECT_NEAR(time_in(msg), t_hit, 1e-3 * t_hit) << msg;
}

// ---- zero and negative times of flight ----------------------------------------------------------

TEST(EngineTimeOfFlight, ZeroReturnsTheInitialStateAndIdentities) {
  for (int order : {0, 1, 2}) {
    Problem p = leo_problem();
    p.t0 = 123.5;
    p.tf = 123.5;
    p.order = order;
    const Result r = sens::propagate(two_body(), variational, p);
    EXPECT_EQ(r.xf, p.x0);
    EXPECT_EQ(r.t0, 123.5);
    EXPECT_EQ(r.tf, 123.5);
    EXPECT_EQ(r.steps, 0);
    EXPECT_EQ(r.order, order);
    if (order >= 1) {
      ASSERT_EQ(r.stm.size(), 36u);
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) EXPECT_EQ(r.stm[i * 6 + j], i == j ? 1.0 : 0.0) << i << "," << j;
    } else {
      EXPECT_TRUE(r.stm.empty());
    }
    if (order == 2) {
      ASSERT_EQ(r.stt.size(), 216u);
      for (double v : r.stt) EXPECT_EQ(v, 0.0);
    } else {
      EXPECT_TRUE(r.stt.empty());
    }
  }
}

TEST(EngineTimeOfFlight, NegativePropagatesBackwards) {
  Problem fwd = leo_problem(3000.0);
  fwd.order = 1;
  const Result a = sens::propagate(two_body(), variational, fwd);
  EXPECT_GT(a.steps, 0);

  Problem back = fwd;
  back.x0 = a.xf;
  back.t0 = 3000.0;
  back.tf = 0.0;
  const Result b = sens::propagate(two_body(), variational, back);
  EXPECT_GT(b.steps, 0);
  EXPECT_EQ(b.tf, 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(b.xf[i], fwd.x0[i], 1e-8) << i;   // km
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(b.xf[i], fwd.x0[i], 1e-11) << i;  // km/s
  // The backward STM is the inverse of the forward one.
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      double s = 0.0;
      for (int k = 0; k < 6; ++k) s += b.stm[i * 6 + k] * a.stm[k * 6 + j];
      EXPECT_NEAR(s, i == j ? 1.0 : 0.0, 1e-8) << i << "," << j;
    }

  // t0 = 0, tf < 0: the state at -3000 s, which forward propagation brings back to x0.
  Problem neg = leo_problem(-3000.0);
  const Result c = sens::propagate(two_body(), variational, neg);
  EXPECT_EQ(c.tf, -3000.0);
  EXPECT_GT(c.steps, 0);
  Problem again = leo_problem();
  again.x0 = c.xf;
  again.t0 = -3000.0;
  again.tf = 0.0;
  const Result d = sens::propagate(two_body(), variational, again);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(d.xf[i], neg.x0[i], 1e-8) << i;
  for (int i = 3; i < 6; ++i) EXPECT_NEAR(d.xf[i], neg.x0[i], 1e-11) << i;
  // Backwards really goes the other way: starting with vy = 7.5 km/s, y is about -750 km at -100 s.
  const Result e = sens::propagate(two_body(), variational, leo_problem(-100.0));
  EXPECT_NEAR(e.xf[1], 100.0 - 750.0, 10.0);
}

}  // namespace

// ---- monitoring and cancellation ----------------------------------------------------------------

namespace {
// Counts the reports and says stop after `limit` of them.
struct StopAfter final : Monitor {
  explicit StopAfter(int n) : limit(n) {}
  bool progress(double t, double t0, double tf, long steps) override {
    ++calls;
    last_t = t;
    EXPECT_GE(steps, 1);
    EXPECT_LE(t0, t);
    EXPECT_LE(t, tf);
    return calls < limit;
  }
  int limit, calls = 0;
  double last_t = 0.0;
};
}  // namespace

TEST(EngineMonitor, EveryBackendReportsProgressAndStopsWhenAsked) {
  Problem p = leo_problem(40 * 6000.0);  // ~ 40 revolutions: thousands of steps
  p.order = 1;
  for (const auto* name : {"variational", "dual", "hyperdual", "finite-difference", "complex-step"}) {
    SCOPED_TRACE(name);
    const auto b = create_cpu_backend(name);
    StopAfter go_on(1 << 30);
    p.monitor = &go_on;
    EXPECT_NO_THROW((void)sens::propagate(two_body(), *b, p));
    EXPECT_GT(go_on.calls, 0);
    StopAfter stop(3);
    p.monitor = &stop;
    try {
      sens::propagate(two_body(), *b, p).throw_if_failed();
      ADD_FAILURE() << "expected a cancellation";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::cancelled);
      EXPECT_NE(std::string(e.what()).find(fmt::format("stopped on request at t = {:.17g}", stop.last_t)),
                std::string::npos)
          << e.what();
    }
    EXPECT_EQ(stop.calls, 3);
  }
}

TEST(EngineIntegration, AZeroStartingStepIsAnImmediateUnderflow) {
  // A circular equatorial orbit has zero components; with atol = 1e-160 their weights make Hairer's
  // starting step 0 at t0 = 0, where the rounding floor 16 eps |t| is 0 too: it used to take 50
  // million zero-length steps (over a minute) before "too many steps".
  Problem p = leo_problem(1000.0);
  p.x0 = {7000.0, 0.0, 0.0, 0.0, 7.5, 0.0};
  p.order = 0;
  p.integrator.atol = 1e-160;
  try {
    sens::propagate(two_body(), variational, p).throw_if_failed();
    ADD_FAILURE() << "expected a step-size underflow";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::integration);
    EXPECT_EQ(std::string(e.what()).rfind("variational: step-size underflow at t = 0 (step 0)", 0), 0u) << e.what();
  }
}

// A numerical failure is a status with the partial result, not an exception.
TEST(EngineIntegration, AFailureIsAStatusWithThePartialResultUpToIt) {
  // Free fall from rest into the centre: a step-size underflow just before r = 0.
  Problem p;
  p.x0 = {7000.0, 0, 0, 0, 0, 0};
  p.tf = 3000.0;
  const double t_hit = std::numbers::pi / 2.0 * std::sqrt(7000.0 * 7000.0 * 7000.0 / (2.0 * mu_earth));
  for (const auto* name : {"variational", "dual", "hyperdual", "complex-step", "finite-difference"}) {
    SCOPED_TRACE(name);
    const auto b = create_cpu_backend(name);
    p.order = b->computes(2) ? 2 : 1;
    Result r;
    ASSERT_NO_THROW(r = sens::propagate(two_body(), *b, p));
    EXPECT_FALSE(r.ok());
    EXPECT_EQ(r.status, IntegrationStatus::step_size_underflow);
    EXPECT_EQ(r.message.rfind(std::string(name) + ": step-size underflow at t = ", 0), 0u) << r.message;
    EXPECT_NEAR(r.t_end, t_hit, 1e-3 * t_hit);
    EXPECT_LT(r.t_end, t_hit);
    // The state where it stopped: fallen almost to the centre, still on the x axis.
    ASSERT_EQ(r.xf.size(), 6u);
    EXPECT_LT(r.xf[0], 100.0);
    EXPECT_GT(r.xf[0], 0.0);
    if (name != std::string("finite-difference")) {  // and the derivatives up to there
      ASSERT_EQ(r.stm.size(), 36u);
      for (double v : r.stm) EXPECT_TRUE(std::isfinite(v));
    }
    try {
      r.throw_if_failed();
      ADD_FAILURE();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::integration);
      EXPECT_EQ(std::string(e.what()), r.message);
    }
  }
  // The partial results of the exact backends that integrate in the derivative scalar are the same
  // arithmetic, so the same bits, as their full results are.
  p.order = 1;
  const Result rd = sens::propagate(two_body(), *backends::dual::create(), p);
  Problem directional = p;
  directional.options = {{"rhs", "directional"}};
  const Result rv = sens::propagate(two_body(), *backends::variational::create(), directional);
  const Result rh = sens::propagate(two_body(), *backends::hyperdual::create(), p);
  EXPECT_EQ(rd.t_end, rv.t_end);
  EXPECT_EQ(rd.xf, rv.xf);
  EXPECT_EQ(rd.stm, rv.stm);
  EXPECT_EQ(rd.stm, rh.stm);
}

TEST(EngineResult, TypedViewsOfTheFlatArrays) {
  Problem p = leo_problem(3000.0);
  p.order = 2;
  const Result r = sens::propagate(two_body(), *backends::hyperdual::create(), p);
  ASSERT_TRUE(r.ok());
  const auto phi = r.stm_matrix();
  ASSERT_EQ(phi.rows(), 6);
  ASSERT_EQ(phi.cols(), 6);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_EQ(phi(i, j), r.stm[static_cast<std::size_t>(i) * 6 + j]);
  // The two-body flow is Hamiltonian: det Phi = 1.
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  EXPECT_NEAR(Mat6(phi).determinant(), 1.0, 1e-9);
  for (int i = 0; i < 6; ++i) {
    const auto slab = r.stt_slab(i);
    EXPECT_EQ(slab(1, 2), r.stt_entry(i, 1, 2));
    EXPECT_EQ((slab - slab.transpose()).cwiseAbs().maxCoeff(), 0.0);  // d2/dx_j dx_k = d2/dx_k dx_j
  }
  EXPECT_EQ(r.xf_vector()(0), r.xf[0]);
  EXPECT_EQ(r.dxf_du_matrix().size(), 0);  // no controls
}
