// sens benchmark: propagation time of the state, state + STM and state + STM + STT.
//
// The GPU paper's CPU study (Arora, Russell, Vuduc, "Results", Tables 4 and 5): the Table 1 orbit
// (a = 8300 km, e = 0.49, i = 35 deg, argp = 9 deg, RAAN = 20 deg, nu = 0) about a point-mass
// Earth, propagated 4.25 ... 200 days at rtol = atol = 1e-14. The figure of merit is the cost of a
// sensitivity relative to the state alone, the paper's Eq. 7:
//
//   speedup_max = T(state + sensitivities) / T(state).
//
// Rows (each one benchmark, named "<impl>/<quantity>/<tof days>"):
//   sens.variational   state (order 0), stm (order 1), stt (order 2): the CPU reference
//   sens.dual          stm
//   sens.hyperdual     stt (mode=vector) and stt_pairs (mode=pairs)
//   sens.fd_cd5        stm and stt (finite-difference, stencil=5, default step, mesh=frozen);
//                      the STT is ~290 propagations and only timed up to --sens_fd_stt_max_days
//   sens.complex_step  stm
//   odeint.rkf78       state, stm, stt: Boost.Odeint's runge_kutta_fehlberg78 driven by
//                      controlled_runge_kutta + integrate_adaptive at the same abs/rel tolerance,
//                      with HAND-WRITTEN variational equations (the baseline only; the engine
//                      never hand-writes derivatives). Odeint's default error checker controls
//                      every component of the augmented state, so its STM/STT runs take more
//                      steps than its state run; the `steps` counter shows it.
//
// The engine is called through sens::propagate with the backend classes and
// the in-tree two_body model (sens_in_tree: its plugin, loaded from the build tree).
//
// Extra flags (besides Google Benchmark's own --benchmark_*):
//   --sens_csv=PATH             write the long-format table (one line per benchmark) as CSV
//   --sens_md=PATH              write the tables as markdown
//   --sens_rows=4.25,17         restrict the TOF rows (days)
//   --sens_fd_stt_max_days=D    longest TOF for the finite-difference STT row (default 25)
//   --sens_note=TEXT            a line copied into the markdown (e.g. "machine was loaded")
//   --sens_revision=TEXT        the source revision, copied into the markdown
//   --sens_plain_update         the plain update x + h sum b_i k_i instead of the compensated one
//                               (IntegratorOptions::compensated = false): what the compensation costs
//   --sens_no_check             skip the start-up check of the odeint baseline against the engine
//                               (for profiling one benchmark alone)
// The tables use, per benchmark, the median over repetitions of the CPU time per iteration
// (--benchmark_repetitions=N; with one repetition, that one value).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "cpu_backends.hpp"

// Odeint's steppers copy default-constructed std::array buffers (m_x_tmp, m_F) when a controlled
// stepper is made; g++ 12 flags that copy of Boost's own members as -Wuninitialized.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/numeric/odeint.hpp>
#pragma GCC diagnostic pop
#include <fmt/format.h>

#include <sens/backend_support.hpp>
#include <sens/backends/complex_step.hpp>
#include <sens/backends/dual.hpp>
#include <sens/backends/finite_difference.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/variational.hpp>
#include <sens/compare.hpp>
#include <sens/elements.hpp>
#include <sens/engine.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <sens_in_tree/in_tree.hpp>

namespace {

constexpr double k_day = 86400.0;
using sens_bench::k_mu;
constexpr double k_tol = 1e-14;  // rtol = atol, the seed's "unitless tolerance"

// The seed's Table 4 / Table 5 CPU seconds (state only, state + STM, state + STM + STT), for the
// ratio columns of the markdown; "-" where a row is missing.
struct SeedRow {
  double tof, state4, stm, state5, stt;
};
constexpr SeedRow k_seed_rows[] = {{4.25, 0.10, 0.38, 0.10, 3.58},    {17.0, 0.39, 1.52, 0.39, 14.29},
                                   {25.0, 0.58, 2.29, 0.59, 21.63},   {68.0, 1.54, 6.11, 1.53, 56.10},
                                   {100.0, 2.32, 9.15, 2.31, 85.00},  {136.0, 3.09, 12.19, 3.06, 112.50},
                                   {200.0, 4.54, 17.86, 4.48, 167.70}};

using sens_bench::seed_state;

std::string tof_label(double days) {
  std::string s = fmt::format("{:g}", days);
  return s;
}

// ---------------------------------------------------------------------------------------------
// The odeint baseline: two-body state, STM and STT with hand-written variational equations.
//
// f(x) = (v, -mu r / |r|^3). Its Jacobian is A = [[0, I], [G, 0]] with
//   G_ik = d a_i / d r_k = mu (3 r_i r_k - |r|^2 delta_ik) / |r|^5,
// and its only nonzero second derivatives are those of the acceleration in the position,
//   T_ijk = d2 a_i / dr_j dr_k = 3 mu (delta_ij r_k + delta_ik r_j + delta_jk r_i) / |r|^5
//                                - 15 mu r_i r_j r_k / |r|^7.
// Seed Eq. 2 and 3: dPhi/dt = A Phi; dPsi^i_ab/dt = A_ij Psi^j_ab + f^i_jk Phi^j_a Phi^k_b, the
// full 6 x 6 x 6 tensor (258 equations, as the seed integrates). The block structure of A and of
// f_xx is exploited (only 3 of 6 rows are nontrivial), as a careful hand-written code would.
// ---------------------------------------------------------------------------------------------
namespace baseline {

template <std::size_t N>
using state_t = std::array<double, N>;

struct Geometry {
  double r[3];
  double g[3][3];  // G
  double inv_r3;
};

inline Geometry geometry(const double* x, double mu) {
  Geometry geo{};
  for (int i = 0; i < 3; ++i) geo.r[i] = x[i];
  const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  const double r = std::sqrt(r2);
  geo.inv_r3 = 1.0 / (r2 * r);
  const double inv_r5 = geo.inv_r3 / r2;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      geo.g[i][k] = mu * (3.0 * x[i] * x[k] - (i == k ? r2 : 0.0)) * inv_r5;
    }
  }
  return geo;
}

inline void state_rhs(const double* x, double* dx, double mu, double inv_r3) {
  dx[0] = x[3];
  dx[1] = x[4];
  dx[2] = x[5];
  const double k = -mu * inv_r3;
  dx[3] = k * x[0];
  dx[4] = k * x[1];
  dx[5] = k * x[2];
}

// Phi stored row-major after the state: x[6 + 6 i + a] = Phi_ia.
inline void stm_rhs(const double* phi, double* dphi, const Geometry& geo) {
  for (int i = 0; i < 3; ++i) {
    for (int a = 0; a < 6; ++a) dphi[6 * i + a] = phi[6 * (i + 3) + a];
  }
  for (int i = 0; i < 3; ++i) {
    for (int a = 0; a < 6; ++a) {
      dphi[6 * (i + 3) + a] = geo.g[i][0] * phi[a] + geo.g[i][1] * phi[6 + a] + geo.g[i][2] * phi[12 + a];
    }
  }
}

struct StateSystem {
  double mu;
  long* evals;
  void operator()(const state_t<6>& x, state_t<6>& dx, double /*t*/) const {
    ++*evals;
    const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    state_rhs(x.data(), dx.data(), mu, 1.0 / (r2 * std::sqrt(r2)));
  }
};

struct StmSystem {
  double mu;
  long* evals;
  void operator()(const state_t<42>& x, state_t<42>& dx, double /*t*/) const {
    ++*evals;
    const Geometry geo = geometry(x.data(), mu);
    state_rhs(x.data(), dx.data(), mu, geo.inv_r3);
    stm_rhs(x.data() + 6, dx.data() + 6, geo);
  }
};

// Psi stored after Phi: x[42 + 36 i + 6 a + b] = Psi_iab.
struct SttSystem {
  double mu;
  long* evals;
  void operator()(const state_t<258>& x, state_t<258>& dx, double /*t*/) const {
    ++*evals;
    const Geometry geo = geometry(x.data(), mu);
    state_rhs(x.data(), dx.data(), mu, geo.inv_r3);
    const double* phi = x.data() + 6;
    stm_rhs(phi, dx.data() + 6, geo);

    const double* psi = x.data() + 42;
    double* dpsi = dx.data() + 42;
    const double r2 = geo.r[0] * geo.r[0] + geo.r[1] * geo.r[1] + geo.r[2] * geo.r[2];
    const double c3 = 3.0 * mu * geo.inv_r3 / r2;           // 3 mu / r^5
    const double c15 = 15.0 * mu * geo.inv_r3 / (r2 * r2);  // 15 mu / r^7
    double t[3][3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          t[i][j][k] = c3 * ((i == j ? geo.r[k] : 0.0) + (i == k ? geo.r[j] : 0.0) + (j == k ? geo.r[i] : 0.0)) -
                       c15 * geo.r[i] * geo.r[j] * geo.r[k];
    // W_ika = sum_j T_ijk Phi_ja
    double w[3][3][6];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 6; ++a)
          w[i][k][a] = t[i][0][k] * phi[a] + t[i][1][k] * phi[6 + a] + t[i][2][k] * phi[12 + a];
    for (int i = 0; i < 3; ++i) {
      for (int ab = 0; ab < 36; ++ab) dpsi[36 * i + ab] = psi[36 * (i + 3) + ab];
    }
    for (int i = 0; i < 3; ++i) {
      for (int a = 0; a < 6; ++a) {
        for (int b = 0; b < 6; ++b) {
          const int ab = 6 * a + b;
          dpsi[36 * (i + 3) + ab] = geo.g[i][0] * psi[ab] + geo.g[i][1] * psi[36 + ab] + geo.g[i][2] * psi[72 + ab] +
                                    w[i][0][a] * phi[b] + w[i][1][a] * phi[6 + b] + w[i][2][a] * phi[12 + b];
        }
      }
    }
  }
};

struct OdeintRun {
  std::vector<double> x;
  long steps = 0;
  long evals = 0;
};

template <std::size_t N, class System>
OdeintRun integrate(const std::vector<double>& x0, double tf) {
  namespace odeint = boost::numeric::odeint;
  state_t<N> x{};
  std::copy(x0.begin(), x0.end(), x.begin());
  if constexpr (N >= 42) {
    for (int i = 0; i < 6; ++i) x[6 + 7 * i] = 1.0;  // Phi(t0) = I, Psi(t0) = 0
  }
  OdeintRun run;
  const System sys{k_mu, &run.evals};
  // The same error criterion as sens (|err_i| <= atol + rtol |x_i|): odeint's default checker also
  // adds rtol |h dx_i/dt| to the scale (a_dxdt = 1), which loosens it and saves ~9% of the steps.
  using stepper_t = odeint::runge_kutta_fehlberg78<state_t<N>>;
  using checker_t =
      odeint::default_error_checker<double, typename stepper_t::algebra_type, typename stepper_t::operations_type>;
  odeint::controlled_runge_kutta<stepper_t> stepper(checker_t(k_tol, k_tol, 1.0, 0.0));
  run.steps = static_cast<long>(odeint::integrate_adaptive(stepper, sys, x, 0.0, tf, 10.0));
  run.x.assign(x.begin(), x.end());
  return run;
}

}  // namespace baseline

// ---------------------------------------------------------------------------------------------
// Benchmarks.
// ---------------------------------------------------------------------------------------------
struct Fixture : sens_bench::CpuBackends {
  const sens::Dynamics& dynamics = sens_in_tree::model("two_body");
  std::vector<double> x0 = seed_state();
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

bool g_compensated = true;  // --sens_plain_update clears it

void bench_sens(benchmark::State& st, const sens::SensitivityBackend* backend, double days, int order,
                std::map<std::string, std::string> options) {
  Fixture& f = fixture();
  sens::Problem p;
  p.x0 = f.x0;
  p.t0 = 0.0;
  p.tf = days * k_day;
  p.order = order;
  p.integrator.rtol = k_tol;
  p.integrator.atol = k_tol;
  p.integrator.compensated = g_compensated;
  p.options = std::move(options);
  sens::Result r;
  for (auto _ : st) {
    r = sens::propagate(f.dynamics, *backend, p);
    benchmark::DoNotOptimize(r.xf.data());
    benchmark::ClobberMemory();
  }
  st.counters["steps"] = static_cast<double>(r.steps);
  st.counters["rhs_evals"] = static_cast<double>(r.rhs_evaluations);
}

// The state through the generic driver: integrate_adaptive over the virtual Dynamics::rhs, one
// indirect call per stage, the path of every state-only run before the model's compiled
// integration (Dynamics::integrate_compiled); the same bits, kept to measure what that buys.
void bench_generic_state(benchmark::State& st, double days) {
  Fixture& f = fixture();
  sens::IntegratorOptions opt;
  opt.rtol = opt.atol = k_tol;
  opt.compensated = g_compensated;
  const std::vector<double> params = sens::default_parameters(f.dynamics);
  const sens::Dynamics* dynamics = &f.dynamics;
  benchmark::DoNotOptimize(dynamics);  // opaque: the calls stay virtual, as from a plugin
  const sens::BoundRhs<double> rhs{*dynamics, nullptr, params.data()};
  sens::IntegratorWorkspace<double> ws(6);
  std::vector<double> x;
  sens::IntegrationStats stats;
  for (auto _ : st) {
    x = f.x0;
    stats = sens::integrate_adaptive(rhs, 6, 6, 0.0, days * k_day, x.data(), opt, ws);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  st.counters["steps"] = static_cast<double>(stats.steps);
  st.counters["rhs_evals"] = static_cast<double>(stats.rhs_evaluations);
}

template <std::size_t N, class System>
void bench_odeint(benchmark::State& st, double days) {
  const std::vector<double> x0 = fixture().x0;
  baseline::OdeintRun r;
  for (auto _ : st) {
    r = baseline::integrate<N, System>(x0, days * k_day);
    benchmark::DoNotOptimize(r.x.data());
    benchmark::ClobberMemory();
  }
  st.counters["steps"] = static_cast<double>(r.steps);
  st.counters["rhs_evals"] = static_cast<double>(r.evals);
}

// ---------------------------------------------------------------------------------------------
// Collecting the medians and printing the tables.
// ---------------------------------------------------------------------------------------------
struct Sample {
  std::vector<double> seconds;  // CPU seconds per iteration, one per repetition
  double median_aggregate = -1.0;
  double steps = 0.0, rhs = 0.0;
  double median() const {
    if (seconds.empty()) return median_aggregate;
    std::vector<double> s = seconds;
    std::sort(s.begin(), s.end());
    const std::size_t m = s.size() / 2;
    return s.size() % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
  }
  double min() const {
    if (seconds.empty()) return median_aggregate;
    return *std::min_element(seconds.begin(), seconds.end());
  }
};

class TableReporter final : public benchmark::ConsoleReporter {
 public:
  // A display reporter passed to RunSpecifiedBenchmarks ignores --benchmark_color, so colour is
  // decided here: on a terminal only.
  TableReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      const std::string name = run.run_name.function_name;
      Sample& s = m_samples[name];
      const double per_iter = run.iterations > 0 ? run.cpu_accumulated_time / static_cast<double>(run.iterations)
                                                 : run.cpu_accumulated_time;
      if (run.run_type == Run::RT_Iteration) {
        s.seconds.push_back(per_iter);
        if (auto it = run.counters.find("steps"); it != run.counters.end()) s.steps = it->second.value;
        if (auto it = run.counters.find("rhs_evals"); it != run.counters.end()) s.rhs = it->second.value;
      } else if (run.aggregate_name == "median") {
        s.median_aggregate = per_iter;
      }
    }
  }
  const std::map<std::string, Sample>& samples() const { return m_samples; }

 private:
  std::map<std::string, Sample> m_samples;
};

struct Tables {
  const std::map<std::string, Sample>& samples;
  std::vector<double> rows;

  const Sample* get(const std::string& impl, const std::string& quantity, double days) const {
    auto it = samples.find(impl + "/" + quantity + "/" + tof_label(days));
    return it == samples.end() ? nullptr : &it->second;
  }
  double t(const std::string& impl, const std::string& quantity, double days) const {
    const Sample* s = get(impl, quantity, days);
    return s ? s->median() : std::nan("");
  }
};

std::string fmt_s(double v) { return std::isnan(v) ? "-" : fmt::format("{:.4g}", v); }
std::string fmt_r(double v) { return std::isnan(v) ? "-" : fmt::format("{:.2f}", v); }

// Every (impl, quantity) shown in the second table, with its label.
const std::vector<std::array<std::string, 3>>& backend_rows() {
  static const std::vector<std::array<std::string, 3>> rows = {
      {"sens.variational", "stm", "variational STM"},
      {"sens.dual", "stm", "dual STM"},
      {"sens.complex_step", "stm", "complex-step STM"},
      {"sens.fd_cd5", "stm", "finite-difference CD5 STM"},
      {"sens.variational", "stt", "variational STM+STT"},
      {"sens.hyperdual", "stt", "hyperdual vector STM+STT"},
      {"sens.hyperdual", "stt_pairs", "hyperdual pairs STM+STT"},
      {"sens.fd_cd5", "stt", "finite-difference CD5 STM+STT"},
  };
  return rows;
}

std::string markdown(const Tables& tb, const std::string& host, const std::string& note, const std::string& revision) {
  std::ostringstream o;
  o << "# Propagation benchmark on `" << host << "`\n\n";
  o << "Seed orbit (a = 8300 km, e = 0.49, i = 35 deg, argp = 9 deg, RAAN = 20 deg, nu = 0), two-body, "
       "rtol = atol = 1e-14. Median CPU seconds per propagation over the repetitions. Ratios are the "
       "seed's Eq. 7, T(state + sensitivities) / T(state), each against its own code's state-only time.\n\n";
  if (!revision.empty()) o << "Source: " << revision << ".\n\n";
  if (!note.empty()) o << "**Note:** " << note << "\n\n";
  o << "## sens `variational` vs Boost.Odeint `runge_kutta_fehlberg78` (hand-written variational equations)\n\n";
  o << "| TOF (days) | sens state (s) | sens STM (s) | sens STT (s) | sens STM/state | sens STT/state | "
       "odeint state (s) | odeint STM (s) | odeint STT (s) | odeint STM/state | odeint STT/state | "
       "odeint state / sens state | seed CPU STM/state | seed CPU STT/state | steps sens | steps odeint "
       "(state/STM/STT) |\n";
  o << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (double d : tb.rows) {
    const double s0 = tb.t("sens.variational", "state", d), s1 = tb.t("sens.variational", "stm", d),
                 s2 = tb.t("sens.variational", "stt", d);
    const double o0 = tb.t("odeint.rkf78", "state", d), o1 = tb.t("odeint.rkf78", "stm", d),
                 o2 = tb.t("odeint.rkf78", "stt", d);
    double seed1 = std::nan(""), seed2 = std::nan("");
    for (const auto& r : k_seed_rows) {
      if (r.tof == d) {
        seed1 = r.stm / r.state4;
        seed2 = r.stt / r.state5;
      }
    }
    auto steps = [&](const std::string& impl, const std::string& q) {
      const Sample* s = tb.get(impl, q, d);
      return s ? fmt::format("{:.0f}", s->steps) : std::string("-");
    };
    o << "| " << tof_label(d) << " | " << fmt_s(s0) << " | " << fmt_s(s1) << " | " << fmt_s(s2) << " | "
      << fmt_r(s1 / s0) << " | " << fmt_r(s2 / s0) << " | " << fmt_s(o0) << " | " << fmt_s(o1) << " | " << fmt_s(o2)
      << " | " << fmt_r(o1 / o0) << " | " << fmt_r(o2 / o0) << " | " << fmt_r(o0 / s0) << " | " << fmt_r(seed1) << " | "
      << fmt_r(seed2) << " | " << steps("sens.variational", "state") << " | " << steps("odeint.rkf78", "state") << "/"
      << steps("odeint.rkf78", "stm") << "/" << steps("odeint.rkf78", "stt") << " |\n";
  }
  o << "\nTargets (issue 2, one core): odeint state / sens state >= 1.25; sens STM/state <= 3.0; "
       "sens STT/state <= 12.\n\n";
  // The targets against the median over the rows.
  auto median_of = [&](auto&& ratio) {
    std::vector<double> v;
    for (double d : tb.rows) {
      const double r = ratio(d);
      if (!std::isnan(r)) v.push_back(r);
    }
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  const double speed =
      median_of([&](double d) { return tb.t("odeint.rkf78", "state", d) / tb.t("sens.variational", "state", d); });
  const double stm =
      median_of([&](double d) { return tb.t("sens.variational", "stm", d) / tb.t("sens.variational", "state", d); });
  const double stt =
      median_of([&](double d) { return tb.t("sens.variational", "stt", d) / tb.t("sens.variational", "state", d); });
  auto verdict = [](double v, double target, bool at_least) {
    if (std::isnan(v)) return std::string("not measured");
    return (at_least ? v >= target : v <= target) ? std::string("met") : std::string("missed");
  };
  o << "Median over the rows: odeint state / sens state = " << fmt_r(speed) << " (" << verdict(speed, 1.25, true)
    << "), sens STM/state = " << fmt_r(stm) << " (" << verdict(stm, 3.0, false) << "), sens STT/state = " << fmt_r(stt)
    << " (" << verdict(stt, 12.0, false) << ").\n\n";
  o << "The state through the generic driver (the virtual rhs, one indirect call per stage: every "
       "state-only run before the model's compiled integration): ";
  {
    bool first_row = true;
    for (double d : tb.rows) {
      const double g = tb.t("sens.generic", "state", d), c = tb.t("sens.variational", "state", d),
                   o0 = tb.t("odeint.rkf78", "state", d);
      o << (first_row ? "" : "; ") << tof_label(d) << " d: " << fmt_s(g) << " s, generic / compiled = " << fmt_r(g / c)
        << ", odeint state / generic = " << fmt_r(o0 / g);
      first_row = false;
    }
  }
  o << ".\n\n";
  // Odeint's augmented runs take more steps (its error control covers every component), so its
  // ratios per step are the cost of the hand-written equations alone.
  o << "Odeint's ratios per step (time per accepted step, STM or STT run over state run): ";
  bool first = true;
  for (double d : tb.rows) {
    const Sample *s0 = tb.get("odeint.rkf78", "state", d), *s1 = tb.get("odeint.rkf78", "stm", d),
                 *s2 = tb.get("odeint.rkf78", "stt", d);
    if (!s0 || s0->steps <= 0) continue;
    const double per0 = s0->median() / s0->steps;
    o << (first ? "" : "; ") << tof_label(d)
      << " d: " << (s1 && s1->steps > 0 ? fmt_r(s1->median() / s1->steps / per0) : std::string("-")) << " / "
      << (s2 && s2->steps > 0 ? fmt_r(s2->median() / s2->steps / per0) : std::string("-"));
    first = false;
  }
  o << ".\n\n";

  o << "## Every backend: seconds (ratio to sens `variational` state only)\n\n";
  o << "| TOF (days) | sens state (s) |";
  for (const auto& r : backend_rows()) o << " " << r[2] << " |";
  o << "\n|---:|---:|";
  for (std::size_t i = 0; i < backend_rows().size(); ++i) o << "---:|";
  o << "\n";
  for (double d : tb.rows) {
    const double s0 = tb.t("sens.variational", "state", d);
    o << "| " << tof_label(d) << " | " << fmt_s(s0) << " |";
    for (const auto& r : backend_rows()) {
      const double v = tb.t(r[0], r[1], d);
      o << " " << (std::isnan(v) ? std::string("-") : fmt_s(v) + " (" + fmt_r(v / s0) + ")") << " |";
    }
    o << "\n";
  }
  o << "\n`-`: not run (the finite-difference STT, ~290 propagations, is timed on the short rows only; "
       "see --sens_fd_stt_max_days).\n";
  return o.str();
}

std::string csv(const Tables& tb, const std::string& host) {
  std::ostringstream o;
  o << "host,tof_days,impl,quantity,seconds_median,seconds_min,repetitions,ratio_to_own_state,steps,rhs_evaluations\n";
  for (const auto& [name, s] : tb.samples) {
    const auto p1 = name.find('/'), p2 = name.rfind('/');
    const std::string impl = name.substr(0, p1), quantity = name.substr(p1 + 1, p2 - p1 - 1);
    const double days = std::stod(name.substr(p2 + 1));
    const std::string state_impl = impl.rfind("odeint", 0) == 0 ? impl : std::string("sens.variational");
    const double s0 = tb.t(state_impl, "state", days);
    o << host << "," << tof_label(days) << "," << impl << "," << quantity << "," << fmt::format("{:.6e}", s.median())
      << "," << fmt::format("{:.6e}", s.min()) << "," << std::max<std::size_t>(s.seconds.size(), 1) << ","
      << (std::isnan(s0) ? std::string("") : fmt::format("{:.4f}", s.median() / s0)) << ","
      << fmt::format("{:.0f}", s.steps) << "," << fmt::format("{:.0f}", s.rhs) << "\n";
  }
  return o.str();
}

// Max |a - b| / max |b|, the `sens validate` metric (NaN when a difference is NaN).
double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  return sens::max_relative_difference(a, b);
}

// Sanity check of the hand-written baseline against the engine (4.25 days): both integrate the
// same ODE to 1e-14, so they agree to the integrators' accuracy, not to rounding.
std::string baseline_check() {
  Fixture& f = fixture();
  sens::Problem p;
  p.x0 = f.x0;
  p.tf = 4.25 * k_day;
  p.order = 2;
  p.options = {{"rhs", "directional"}};
  const sens::Result r = sens::propagate(f.dynamics, f.variational, p);
  const auto o = baseline::integrate<258, baseline::SttSystem>(f.x0, p.tf);
  const std::vector<double> xf(o.x.begin(), o.x.begin() + 6), stm(o.x.begin() + 6, o.x.begin() + 42),
      stt(o.x.begin() + 42, o.x.end());
  return fmt::format(
      "odeint baseline vs sens variational at 4.25 days (max |a-b|/max|b|): xf {:.2e}, STM {:.2e}, STT {:.2e}",
      rel_diff(xf, r.xf), rel_diff(stm, r.stm), rel_diff(stt, r.stt));
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  std::string h(buf);
  if (auto dot = h.find('.'); dot != std::string::npos) h.resize(dot);
  return h.empty() ? "unknown" : h;
}

using sens_bench::take_flag;

}  // namespace

int main(int argc, char** argv) {
  std::string csv_path, md_path, rows_arg, fd_max = "25", note, revision;
  std::vector<char*> rest;
  bool check_baseline = true;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && std::strcmp(argv[i], "--sens_no_check") == 0) {
      check_baseline = false;
      continue;
    }
    if (i > 0 && std::strcmp(argv[i], "--sens_plain_update") == 0) {
      g_compensated = false;
      continue;
    }
    if (i > 0 && (take_flag(argv[i], "--sens_csv", csv_path) || take_flag(argv[i], "--sens_md", md_path) ||
                  take_flag(argv[i], "--sens_rows", rows_arg) || take_flag(argv[i], "--sens_fd_stt_max_days", fd_max) ||
                  take_flag(argv[i], "--sens_note", note) || take_flag(argv[i], "--sens_revision", revision))) {
      continue;
    }
    rest.push_back(argv[i]);
  }
  int rest_argc = static_cast<int>(rest.size());
  rest.push_back(nullptr);

  std::vector<double> rows = {4.25, 17, 25, 68, 100, 136, 200};
  if (!rows_arg.empty()) {
    rows.clear();
    std::stringstream ss(rows_arg);
    for (std::string item; std::getline(ss, item, ',');) rows.push_back(std::stod(item));
  }
  const double fd_stt_max_days = std::stod(fd_max);

  Fixture& f = fixture();
  auto add = [](const std::string& name, auto fn) {
    benchmark::RegisterBenchmark(name.c_str(), fn)->Unit(benchmark::kMillisecond);
  };
  using Opts = std::map<std::string, std::string>;
  for (double d : rows) {
    const std::string l = tof_label(d);
    // variational with rhs=directional, the fast path the committed results measure (its default,
    // rhs=explicit, is the independent reference of `sens validate`).
    const Opts directional = {{"rhs", "directional"}};
    add("sens.variational/state/" + l, [&f, d](benchmark::State& st) { bench_sens(st, &f.variational, d, 0, {}); });
    add("sens.generic/state/" + l, [d](benchmark::State& st) { bench_generic_state(st, d); });
    add("sens.variational/stm/" + l,
        [&f, d, directional](benchmark::State& st) { bench_sens(st, &f.variational, d, 1, directional); });
    add("sens.variational/stt/" + l,
        [&f, d, directional](benchmark::State& st) { bench_sens(st, &f.variational, d, 2, directional); });
    add("odeint.rkf78/state/" + l, [d](benchmark::State& st) { bench_odeint<6, baseline::StateSystem>(st, d); });
    add("odeint.rkf78/stm/" + l, [d](benchmark::State& st) { bench_odeint<42, baseline::StmSystem>(st, d); });
    add("odeint.rkf78/stt/" + l, [d](benchmark::State& st) { bench_odeint<258, baseline::SttSystem>(st, d); });
    add("sens.dual/stm/" + l, [&f, d](benchmark::State& st) { bench_sens(st, &f.dual, d, 1, {}); });
    add("sens.complex_step/stm/" + l, [&f, d](benchmark::State& st) { bench_sens(st, &f.complex_step, d, 1, {}); });
    add("sens.hyperdual/stt/" + l, [&f, d](benchmark::State& st) {
      bench_sens(st, &f.hyperdual, d, 2, Opts{{"mode", "vector"}});
    });
    add("sens.hyperdual/stt_pairs/" + l, [&f, d](benchmark::State& st) {
      bench_sens(st, &f.hyperdual, d, 2, Opts{{"mode", "pairs"}});
    });
    add("sens.fd_cd5/stm/" + l, [&f, d](benchmark::State& st) {
      bench_sens(st, &f.finite_difference, d, 1, Opts{{"stencil", "5"}, {"mesh", "frozen"}});
    });
    if (d <= fd_stt_max_days) {
      add("sens.fd_cd5/stt/" + l, [&f, d](benchmark::State& st) {
        bench_sens(st, &f.finite_difference, d, 2, Opts{{"stencil", "5"}, {"mesh", "frozen"}});
      });
    }
  }

  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 1;

  const std::string check = check_baseline ? baseline_check() : std::string("(baseline check skipped)");
  std::cerr << check << "\n";

  TableReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  const Tables tb{reporter.samples(), rows};
  const std::string host = host_name();
  const std::string md = markdown(tb, host, note, revision) + "\n" + check + ".\n";
  std::cout << "\n" << md;
  if (!md_path.empty()) std::ofstream(md_path) << md;
  if (!csv_path.empty()) std::ofstream(csv_path) << csv(tb, host);
  return 0;
}
