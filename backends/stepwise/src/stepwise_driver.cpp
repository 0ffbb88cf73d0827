#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <sens/backend_support.hpp>
#include <sens/backends/stepwise_driver.hpp>
#include <sens/backends/stepwise_host.hpp>
#include <sens/diff/seeds.hpp>
#include <sens/error.hpp>
#include <sens/integrator/integrate.hpp>

SENS_BEGIN_NAMESPACE
namespace stepwise {

const char* reduce_name(Reduce r) {
  switch (r) {
    case Reduce::chunked:
      return "chunked";
    case Reduce::sequential:
      return "sequential";
    case Reduce::tree:
      return "tree";
  }
  return "?";
}

DriverOptions parse_driver_options(const OptionValues& opts, std::string_view backend, const OptionRules& rules) {
  auto multiple_of = [&](const char* key, long v) {
    if (rules.multiple > 1 && v % rules.multiple != 0)
      throw Error(ErrorKind::invalid_input, fmt::format("backend '{}': option {} must be a multiple of {}, but {} was "
                                                        "given",
                                                        backend, key, rules.multiple, v));
  };
  DriverOptions o;
  o.nsub = opts.integer("nsub", rules.nsub_auto > 0 ? 0 : 1, rules.max);
  if (o.nsub == 0) o.nsub = rules.nsub_auto;
  multiple_of("nsub", o.nsub);
  o.tail_nsub = opts.integer("tail_nsub", 0, rules.max);
  multiple_of("tail_nsub", o.tail_nsub);
  const std::string& reduce = opts.choice("reduce", {"chunked", "sequential", "tree"});
  o.reduce = reduce == "chunked" ? Reduce::chunked : reduce == "sequential" ? Reduce::sequential : Reduce::tree;
  o.chunk = static_cast<int>(opts.integer("chunk", 1, 1L << 20));
  return o;
}

bool HandOffRule::tail(double t0, double tf, double t_next, long recorded) const {
  return tail_nsub > 0 && tail_nsub < nsub && fewer_steps_left_than(t0, tf, t_next, recorded, horizon);
}

long rhs_evaluations_per_step(int w, int order, Method method) {
  const int blocks =
      w <= SENS_MAX_WIDTH ? 1 : (order == 2 ? diff::second_order_blocks(w) : diff::first_order_blocks(w));
  const long stages = with_tableau(method, [](auto tab) { return static_cast<long>(decltype(tab)::stages); });
  return stages * blocks;
}

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// The observer of the state integration: writes each accepted step into the executor's buffer,
// hands sub-trajectories off by the rule, and stops the integration once the executor failed.
class Recorder {
 public:
  Recorder(const Problem& p, int n, const HandOffRule& rule, StepExecutor& ex, Result& r)
      : m_p(p), m_n(n), m_rule(rule), m_ex(ex), m_r(r), m_first_capacity(std::min(rule.nsub, 4096L)) {
    fresh();
  }

  bool operator()(double tj, double hj, const double* xj, const double* /*x_next*/) {
    if (m_filled == m_capacity) {  // grow towards nsub (beyond only where a hand-off waits for its granule)
      m_capacity = std::max(m_filled + 1, std::min(2 * m_capacity, m_rule.nsub));
      m_buf = m_ex.records(m_capacity);
    }
    double* q = m_buf + m_filled * (m_n + 2);
    q[0] = tj;
    q[1] = hj;
    std::copy(xj, xj + m_n, q + 2);
    if (m_p.record_mesh) {
      m_r.mesh_t.push_back(tj);
      m_r.mesh_h.push_back(hj);
    }
    ++m_filled;
    ++m_recorded;
    if (m_rule.hand_off(m_filled, m_rule.tail(m_p.t0, m_p.tf, tj + hj, m_recorded))) {
      const auto t0 = Clock::now();
      submit();
      fresh();
      m_times.handoff_ms += ms_since(t0);
    }
    return !m_ex.failed();
  }

  // After the integration: the last, partial sub-trajectory.
  void flush() {
    if (m_filled > 0) submit();
  }
  [[nodiscard]] DriverTimes& times() { return m_times; }

 private:
  void submit() {
    m_ex.submit(m_filled);
    ++m_times.sub_trajectories;
    m_filled = 0;
  }
  void fresh() {
    m_capacity = m_first_capacity;
    m_buf = m_ex.records(m_capacity);
  }

  const Problem& m_p;
  int m_n;
  const HandOffRule& m_rule;
  StepExecutor& m_ex;
  Result& m_r;
  long m_first_capacity, m_capacity = 0, m_filled = 0, m_recorded = 0;
  double* m_buf = nullptr;
  DriverTimes m_times;
};

}  // namespace

Result propagate_stepwise(std::string_view backend, const Dynamics& d, const Problem& p, const HandOffRule& rule,
                          StepExecutor& ex) {
  if (p.order != 1 && p.order != 2)
    throw Error(ErrorKind::unsupported,
                fmt::format("backend '{}' computes orders 1 and 2, but order {} was requested", backend, p.order));
  Result r = make_result(d, p);
  const int n = r.n, w = r.n + r.m;
  r.xf = p.x0;
  IntegrationStats stats;
  std::vector<double> map;
  DriverTimes times;
  std::exception_ptr failure;  // the executor's, when it stopped the integration
  try {
    Recorder rec(p, n, rule, ex, r);
    auto obs =
        monitored(p, [&rec](double tj, double hj, const double* xj, const double* xn) { return rec(tj, hj, xj, xn); });
    BoundRhs<double> f{d, p.u.data(), p.params.data()};
    IntegratorWorkspace<double> ws(n);
    stats = integrate_double(f, p.t0, p.tf, r.xf.data(), p.integrator, ws, obs);
    if (stats.status == IntegrationStatus::success) {
      const auto t_end = Clock::now();
      rec.flush();
      map = ex.finish();
      times = rec.times();
      times.tail_ms = ms_since(t_end);
    } else {
      // Failed, stopped by the monitor, or stopped because the executor failed: nothing still
      // queued can be used.
      failure = ex.abandon();
    }
  } catch (...) {
    (void)ex.abandon();  // the work must be done with d and p before they go away
    throw;
  }
  if (failure) std::rethrow_exception(failure);
  require_success(backend, stats, p);
  r.steps = stats.steps;
  r.rejected_steps = stats.rejected_steps;
  // The per-step re-takes, in the derivative scalar.
  r.rhs_evaluations = stats.rhs_evaluations + rhs_evaluations_per_step(w, p.order, p.integrator.method) * stats.steps;
  extract_result(n, r.m, p.order, map.data(), r);
  r.diagnostics.push_back(ex.describe(times));
  return r;
}

}  // namespace stepwise
SENS_END_NAMESPACE
