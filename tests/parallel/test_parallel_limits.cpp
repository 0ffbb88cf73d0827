// The `parallel` backend's limits: memory bounded by the sub-trajectories in
// flight, however slow the workers are against the state integration; and a failure -- of the
// state integration, of a worker, or a cancellation through Problem::monitor -- stops the work at
// once and surfaces its error, instead of computing every per-step map first.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <sens/backends/dual.hpp>
#include <sens/backends/parallel.hpp>
#include <sens/engine.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens/model_adapter.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>

#include "cases.hpp"
#include "sens_test/owned_backend.hpp"
#include "sens_test/test_model.hpp"

namespace {

using namespace sens_test;

// The number after `key` in the diagnostics, or -1 when no line has it.
long diagnostic_number(const sens::Result& r, const std::string& key) {
  for (const auto& line : r.diagnostics) {
    const auto at = line.find(key);
    if (at != std::string::npos) return std::stol(line.substr(at + key.size()));
  }
  return -1;
}

// At order 2 a worker's step map costs 15 state steps (docs/gpu.md), so with one worker the
// records pile up unless the integrating thread waits: the peak number of sub-trajectories in
// flight (handed off, not yet folded in) must stay within 4 per worker, the documented bound,
// while the result stays that of `dual`-level accuracy.
TEST(ParallelLimits, SubTrajectoriesInFlightStayBounded) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const Case c = all_cases()[0];
  for (const char* reduce : {"chunked", "sequential", "tree"}) {
    for (const char* threads : {"2", "3"}) {
      auto p = problem_for(c, 2);
      p.tf = 12 * c.tof;  // over 2000 steps: 130 sub-trajectories of 16
      p.options = {{"threads", threads}, {"nsub", "16"}, {"reduce", reduce}};
      const auto r = sens::propagate(*c.dynamics, par, p);
      const long workers = std::stol(threads) - 1;
      const long peak = diagnostic_number(r, "in flight: peak "), limit = diagnostic_number(r, ", limit ");
      ASSERT_GT(r.steps / 16, 100);
      ASSERT_GE(peak, 1) << "no 'in flight: peak' in the diagnostics";
      EXPECT_LE(peak, 4 * workers) << "reduce " << reduce << " threads " << threads;
      EXPECT_EQ(limit, 4 * workers);
      EXPECT_TRUE(r.mesh_t.empty()) << "the mesh is recorded only when Problem::record_mesh asks";
    }
  }
}

TEST(ParallelLimits, RecordsTheMeshOnlyWhenAsked) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  const sens_test::OwnedBackend dual{sens::backends::dual::create()};
  const Case c = all_cases()[0];
  auto p = problem_for(c, 1);
  p.record_mesh = true;
  const auto ref = sens::propagate(*c.dynamics, dual, p);
  p.options = {{"threads", "3"}, {"nsub", "7"}};
  const auto r = sens::propagate(*c.dynamics, par, p);
  ASSERT_EQ(r.mesh_t.size(), static_cast<std::size_t>(r.steps));
  EXPECT_EQ(r.mesh_t, ref.mesh_t);
  EXPECT_EQ(r.mesh_h, ref.mesh_h);
}

// x'' = -x, with counters: rhs evaluations in double at t > 5, and in a derivative scalar. The
// derivative scalars throw for t > 5 when Throws, and sleep for SlowUs microseconds when set
// (a worker far slower than the integration); double returns NaN for t > NanAfter.
template <bool Throws, int SlowUs, int NanAfter>
struct Counted : GenericModel<2> {
  static constexpr const char* name = "counted_oscillator";
  static constexpr const char* description = "x'' = -x with counters";
  static inline std::atomic<long> double_calls_after_five{0}, derivative_calls{0};
  template <class T>
  static void rhs(double t, const T* x, const T* /*u*/, const double* /*p*/, T* dxdt) {
    if constexpr (std::is_same_v<T, double>) {
      if (t > 5.0) ++double_calls_after_five;
      if (NanAfter > 0 && t > NanAfter) {
        dxdt[0] = dxdt[1] = std::numeric_limits<double>::quiet_NaN();
        return;
      }
    } else {
      ++derivative_calls;
      if (Throws && t > 5.0) throw std::runtime_error("rhs refuses t > 5");
      if (SlowUs > 0) std::this_thread::sleep_for(std::chrono::microseconds(SlowUs));
    }
    dxdt[0] = x[1];
    dxdt[1] = -x[0];
  }
  static void reset() { double_calls_after_five = derivative_calls = 0; }
};

sens::Problem oscillator(double tf, int order, std::map<std::string, std::string> options) {
  sens::Problem p;
  p.x0 = {1.0, 0.0};
  p.tf = tf;
  p.order = order;
  p.integrator.rtol = p.integrator.atol = 1e-10;
  p.options = std::move(options);
  return p;
}

// A worker fails at t = 5 of a 1e5-long trajectory (some 200000 steps): the state integration
// must stop within a few sub-trajectories of the failure, not go on to tf.
TEST(ParallelLimits, AWorkerFailureStopsTheIntegration) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  using M = Counted<true, 0, 0>;
  const sens::ModelDynamics<M> model;
  for (const char* reduce : {"chunked", "sequential", "tree"}) {
    M::reset();
    const auto p = oscillator(1e5, 1, {{"threads", "3"}, {"nsub", "16"}, {"reduce", reduce}});
    try {
      sens::propagate(model, par, p).throw_if_failed();
      ADD_FAILURE() << "no error, reduce " << reduce;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("rhs refuses t > 5"), std::string::npos) << e.what();
    }
    // In flight at most 4 per worker: 8 sub-trajectories of 16 steps, 13 evaluations each.
    EXPECT_LT(M::double_calls_after_five.load(), 13 * 1000) << "reduce " << reduce;
  }
}

// The state integration fails (NaN past t = 60) while the workers, 50 us per derivative rhs, lag
// far behind: the maps still queued when it fails are skipped, not computed.
TEST(ParallelLimits, AnIntegrationFailureSkipsTheQueuedMaps) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  using M = Counted<false, 50, 60>;
  const sens::ModelDynamics<M> model;
  // The steps before the failure, from the state integration alone (the backend's mesh).
  long steps = 0;
  {
    struct F {
      void operator()(double t, const double* x, double* dx) const { M::rhs<double>(t, x, nullptr, nullptr, dx); }
    } f;
    std::vector<double> x{1.0, 0.0};
    sens::IntegratorWorkspace<double> ws(2);
    const auto p = oscillator(1e5, 1, {});
    const auto st = sens::integrate_adaptive(f, 2, 2, 0.0, p.tf, x.data(), p.integrator, ws);
    ASSERT_EQ(st.status, sens::IntegrationStatus::non_finite);
    steps = st.steps;
  }
  ASSERT_GT(steps, 100);
  for (const char* reduce : {"chunked", "sequential", "tree"}) {
    M::reset();
    const auto p = oscillator(1e5, 1, {{"threads", "3"}, {"nsub", "8"}, {"reduce", reduce}});
    try {
      sens::propagate(model, par, p).throw_if_failed();
      ADD_FAILURE() << "no error, reduce " << reduce;
    } catch (const sens::Error& e) {
      EXPECT_EQ(e.kind(), sens::ErrorKind::integration) << e.what();
      EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    }
    // Computing every map would take 13 evaluations per step; at least one sub-trajectory of 8
    // steps must have been left out.
    EXPECT_LE(M::derivative_calls.load(), 13 * (steps - 8)) << "reduce " << reduce << ", " << steps << " steps";
  }
}

// Problem::monitor stops `parallel` like every other backend, with Error(cancelled).
struct StopAt final : sens::Monitor {
  explicit StopAt(double t) : t_stop(t) {}
  bool progress(double t, double, double, long) override {
    ++calls;
    return t < t_stop;
  }
  double t_stop;
  long calls = 0;
};

TEST(ParallelLimits, TheMonitorCancelsThePropagation) {
  const sens_test::OwnedBackend par{sens::backends::parallel::create()};
  using M = Counted<false, 0, 0>;
  const sens::ModelDynamics<M> model;
  for (const char* reduce : {"chunked", "tree"}) {
    M::reset();
    auto p = oscillator(1e5, 2, {{"threads", "3"}, {"nsub", "16"}, {"reduce", reduce}});
    StopAt stop(100.0);
    p.monitor = &stop;
    try {
      sens::propagate(model, par, p).throw_if_failed();
      ADD_FAILURE() << "no cancellation, reduce " << reduce;
    } catch (const sens::Error& e) {
      EXPECT_EQ(e.kind(), sens::ErrorKind::cancelled) << e.what();
      EXPECT_NE(std::string(e.what()).find("stopped on request"), std::string::npos) << e.what();
    }
    EXPECT_GT(stop.calls, 0);
    EXPECT_LT(M::double_calls_after_five.load(), 13 * 5000) << "the integration went on after the cancellation";
    // Without a monitor that stops it, the same propagation completes.
    p.monitor = nullptr;
    p.tf = 50.0;
    EXPECT_NO_THROW((void)sens::propagate(model, par, p));
  }
}

}  // namespace
