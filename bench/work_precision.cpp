// sens_work_precision: STM error against the exact Kepler STM versus CPU time (docs/integrators.md).
//
// The seed orbit (GPU paper Table 1) about a point-mass Earth, propagated 17 days. For each
// tolerance rtol = atol = 1e-10, 1e-11, ... the STM of sens (`variational` and `dual`, each with
// every integration method: RK8(7)13M and Verner 9(8)) is compared with the exact Kepler STM of the test suite
// (tests/support/sens_test/kepler_reference.hpp: the closed-form Kepler map differentiated with
// hyper-dual numbers), as max |Phi - Phi_exact| / max |Phi_exact|, and its CPU time is measured
// (the median of REPS runs, CLOCK_PROCESS_CPUTIME_ID, one thread). The tolerances go down until
// the error stops improving (or the integration fails at the rounding floor). Boost.Odeint's
// runge_kutta_fehlberg78 is on the same axes: its STM with hand-written variational equations
// (Phi' = A Phi, every component error-controlled, as bench/propagation_bench.cpp does) at the
// same tolerances, and its state-only run at 1e-14, the unit of time.
//
// Usage: sens_work_precision [--days=17] [--reps=3] [--per-decade=2] [--csv=PATH]
// (--per-decade: tolerances per decade of the sweep, 2 = half decades.)
// Prints a table and writes the CSV (method,tol,seconds,steps,stm_error,time_over_odeint_state).
#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/numeric/odeint.hpp>
#pragma GCC diagnostic pop

#include <sens/backends/dual.hpp>
#include <sens/backends/variational.hpp>
#include <sens/engine.hpp>
#include <sens/integrator/methods.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <sens_in_tree/in_tree.hpp>

#include "bench_support.hpp"
#include "sens_test/kepler_reference.hpp"

namespace {

using sens_bench::k_mu;

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The median CPU time of reps calls of run (which returns its step count in *steps).
double median_time(int reps, const std::function<void()>& run) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const double t0 = cpu_seconds();
    run();
    t.push_back(cpu_seconds() - t0);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

double stm_error(const std::vector<double>& stm, const std::vector<double>& exact) {
  double scale = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < exact.size(); ++i) {
    scale = std::max(scale, std::fabs(exact[i]));
    worst = std::max(worst, std::fabs(stm[i] - exact[i]));
  }
  return stm.size() == exact.size() ? worst / scale : NAN;
}

// Odeint: x' = f(x), Phi' = A(x) Phi with A = [0 I; G 0], G = mu (3 r r^T - |r|^2 I) / |r|^5.
using State6 = std::array<double, 6>;
using State42 = std::array<double, 42>;
struct StateSystem {
  void operator()(const State6& x, State6& dx, double) const {
    const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const double k = -k_mu / (r2 * std::sqrt(r2));
    for (int i = 0; i < 3; ++i) {
      dx[i] = x[3 + i];
      dx[3 + i] = k * x[i];
    }
  }
};
struct StmSystem {
  void operator()(const State42& x, State42& dx, double) const {
    const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const double r = std::sqrt(r2), inv_r3 = 1.0 / (r2 * r), inv_r5 = inv_r3 / r2;
    double g[3][3];
    for (int i = 0; i < 3; ++i) {
      dx[i] = x[3 + i];
      dx[3 + i] = -k_mu * inv_r3 * x[i];
      for (int j = 0; j < 3; ++j) g[i][j] = k_mu * (3.0 * x[i] * x[j] - (i == j ? r2 : 0.0)) * inv_r5;
    }
    const double* phi = x.data() + 6;
    double* dphi = dx.data() + 6;
    for (int c = 0; c < 6; ++c)
      for (int i = 0; i < 3; ++i) {
        dphi[i * 6 + c] = phi[(3 + i) * 6 + c];
        double s = 0.0;
        for (int k = 0; k < 3; ++k) s += g[i][k] * phi[k * 6 + c];
        dphi[(3 + i) * 6 + c] = s;
      }
  }
};

template <class X, class Sys>
long odeint_run(X& x, double tf, double tol) {
  namespace odeint = boost::numeric::odeint;
  using stepper_t = odeint::runge_kutta_fehlberg78<X>;
  using checker_t =
      odeint::default_error_checker<double, typename stepper_t::algebra_type, typename stepper_t::operations_type>;
  odeint::controlled_runge_kutta<stepper_t> stepper(checker_t(tol, tol, 1.0, 0.0));
  return static_cast<long>(odeint::integrate_adaptive(stepper, Sys{}, x, 0.0, tf, 10.0));
}

struct Row {
  std::string method;
  double tol, seconds;
  long steps;
  double error;
};

}  // namespace

int main(int argc, char** argv) {
  double days = 17.0;
  int reps = 3;
  int per_decade = 2;
  std::string csv;
  for (int a = 1; a < argc; ++a) {
    std::string v;
    if (sens_bench::take_flag(argv[a], "--days", v)) {
      days = std::atof(v.c_str());
    } else if (sens_bench::take_flag(argv[a], "--reps", v)) {
      reps = std::atoi(v.c_str());
    } else if (sens_bench::take_flag(argv[a], "--per-decade", v)) {
      per_decade = std::atoi(v.c_str());
    } else if (sens_bench::take_flag(argv[a], "--csv", v)) {
      csv = v;
    } else {
      std::fprintf(stderr, "sens_work_precision: unknown argument '%s' (--days=D --reps=N --per-decade=K --csv=PATH)\n",
                   argv[a]);
      return 1;
    }
  }
  if (!(days > 0) || reps < 1 || per_decade < 1 || per_decade > 20) {
    std::fprintf(stderr, "sens_work_precision: --days must be > 0, --reps >= 1 and --per-decade in 1..20\n");
    return 1;
  }
  const double tf = days * 86400.0;
  const std::vector<double> x0 = sens_bench::seed_state();
  std::array<double, 6> x0a;
  std::copy(x0.begin(), x0.end(), x0a.begin());
  const auto exact = sens_test::kepler_reference(x0a, tf);

  // The unit of time: odeint's state-only propagation at rtol = atol = 1e-14.
  long odeint_state_steps = 0;
  const double t_unit = median_time(reps, [&] {
    State6 x = x0a;
    odeint_state_steps = odeint_run<State6, StateSystem>(x, tf, 1e-14);
  });

  const sens::Dynamics& dynamics = sens_in_tree::model("two_body");
  const auto variational = sens::backends::variational::create();
  const auto dual = sens::backends::dual::create();
  std::vector<Row> rows;
  auto sweep = [&](const std::string& name, double min_tol,
                   const std::function<std::pair<long, std::vector<double>>(double)>& run) {
    double best = INFINITY;
    for (int k = 0;; ++k) {
      const double tol = 1e-10 * std::pow(10.0, -static_cast<double>(k) / per_decade);
      if (!(tol > 0.9 * min_tol)) break;
      std::pair<long, std::vector<double>> out;
      bool failed = false;
      const double t = median_time(reps, [&] {
        try {
          out = run(tol);
        } catch (const std::exception& e) {
          failed = true;
        }
      });
      if (failed) break;  // the rounding floor: step-size underflow
      const double err = stm_error(out.second, exact.stm);
      rows.push_back({name, tol, t, out.first, err});
      std::printf("%-24s tol %.1e  %8.4f s  %7.2f x odeint state  steps %7ld  STM error %.2e\n", name.c_str(), tol, t,
                  t / t_unit, out.first, err);
      if (!(err < (per_decade > 2 ? 1.0 : 0.9) * best) && tol < 1e-13) break;  // no longer improving
      best = std::min(best, err);
    }
  };
  for (const sens::Method method : sens::all_methods)
    for (const auto* b : {&variational, &dual}) {
      const std::string name = std::string("sens.") + std::string((*b)->name()) +
                               (method == sens::Method::rk87 ? " RK8(7)13M" : " Verner9(8)");
      sweep(name, 1e-17, [&](double tol) {
        sens::Problem p;
        p.x0 = x0;
        p.tf = tf;
        p.order = 1;
        p.integrator.rtol = p.integrator.atol = tol;
        p.integrator.method = method;
        if (b == &variational) p.options = {{"rhs", "directional"}};  // the fast path
        const sens::Result r = sens::propagate(dynamics, **b, p);
        r.throw_if_failed();
        return std::make_pair(r.steps, r.stm);
      });
    }
  // odeint has no rounding floor on the step size: below 1e-15 it only grinds.
  sweep("odeint.rkf78 (hand STM)", 1e-15, [&](double tol) {
    State42 x{};
    std::copy(x0.begin(), x0.end(), x.begin());
    for (int i = 0; i < 6; ++i) x[6 + 7 * i] = 1.0;
    const long steps = odeint_run<State42, StmSystem>(x, tf, tol);
    return std::make_pair(steps, std::vector<double>(x.begin() + 6, x.end()));
  });
  std::printf("odeint.rkf78 state-only at 1e-14: %.4f s (%ld steps), the unit of the time ratio\n", t_unit,
              odeint_state_steps);
  const Row* hit = nullptr;
  for (const auto& r : rows)
    if (r.method.rfind("sens.", 0) == 0 && r.error <= 3e-11 && r.seconds <= 5.4 * t_unit &&
        (hit == nullptr || r.seconds < hit->seconds))
      hit = &r;
  if (hit != nullptr) {
    std::printf("target (STM error <= 3e-11 within 5.4x odeint's state time): MET by %s at tol %.1e (%.2fx, %.2e)\n",
                hit->method.c_str(), hit->tol, hit->seconds / t_unit, hit->error);
  } else {
    std::printf("target (STM error <= 3e-11 within 5.4x odeint's state time): NOT met by any sens row\n");
  }
  if (!csv.empty()) {
    std::ofstream o(csv);
    o << "method,tol,seconds,steps,stm_error,time_over_odeint_state\n";
    o << "odeint.rkf78 state," << 1e-14 << "," << t_unit << "," << odeint_state_steps << ",,1\n";
    for (const auto& r : rows) {
      char line[256];
      std::snprintf(line, sizeof line, "%s,%.3e,%.6f,%ld,%.6e,%.4f\n", r.method.c_str(), r.tol, r.seconds, r.steps,
                    r.error, r.seconds / t_unit);
      o << line;
    }
  }
  return 0;
}
