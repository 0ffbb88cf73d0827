// sens accuracy study: the dual-number paper's derivative-accuracy comparison, reproduced and
// carried over to trajectory sensitivities.
//
// (a) The paper's Figures 2 and 3 (D'Onofrio, Sagliano, Arslantas, section III): f(x) = 1/x^2,
//     relative error eta = |f' - f'_ref| / |f'_ref| of the first derivative versus the step h,
//     1e-1 >= h >= 1e-20, for the central differences CD3, CD5, CD7, the complex step
//     Im f(x + i h) / h and the dual step Dual[f(x + h eps)] / h (paper Eq. 22); and of the second
//     derivative for the CD3, CD5, CD7 second-derivative stencils and the hyper-dual step
//     (eps1 eps2 part of f(x + h eps1 + h eps2)) / h^2 (paper Eq. 32). f'_ref = -2 / x^3 and
//     f''_ref = 6 / x^4 exactly.
// (b) The same curves for the STM of the seed orbit (GPU paper Table 1 orbit, 4.25 days,
//     rtol = atol = 1e-14) against the `dual` backend's STM: `finite-difference` with
//     stencil = 3, 5, 7, step = h (its relative step is h_j = h max(|z_j|, 1)) and mesh = frozen,
//     and `complex-step` with step = h; `variational` and `hyperdual` are exact methods and give
//     step-independent lines. Error: max |a - b| / max |b| over the matrix (`sens validate`'s).
// (c) The STT against `hyperdual` (mode=vector): `finite-difference` stencils at fewer steps (each
//     costs up to ~580 propagations), plus `variational` and `hyperdual` mode=pairs as lines.
//
// Usage: sens_accuracy_study OUT_DIR [--x0=X] [--stt-min-exp=K] [--no-stt]
// Writes OUT_DIR/{scalar_first,scalar_second,stm,stt}.csv and OUT_DIR/summary.md; an exact zero
// error is written as 0 (the plots draw it at a floor).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sens/backends/complex_step.hpp>
#include <sens/backends/dual.hpp>
#include <sens/backends/finite_difference.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/variational.hpp>
#include <sens/compare.hpp>
#include <sens/elements.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "cpu_backends.hpp"

namespace {

// ---------------------------------------------------------------------------------------------
// (a) The scalar study.
// ---------------------------------------------------------------------------------------------

// The paper's test function, written once for every scalar.
template <class T>
T f(const T& x) {
  return 1.0 / (x * x);
}

// Central-difference stencils on the points x + s h, s = -3..3 (the finite-difference backend's
// coefficients; see sens/backends/finite_difference.hpp).
struct Stencil {
  int points;
  double first[7];  // coefficients of f(x + s h), s = -3..3
  double first_div;
  double second[7];
  double second_div;
};
constexpr Stencil k_stencils[] = {
    {3, {0, 0, -1, 0, 1, 0, 0}, 2.0, {0, 0, 1, -2, 1, 0, 0}, 1.0},
    {5, {0, 1, -8, 0, 8, -1, 0}, 12.0, {0, -1, 16, -30, 16, -1, 0}, 12.0},
    {7, {-1, 9, -45, 0, 45, -9, 1}, 60.0, {2, -27, 270, -490, 270, -27, 2}, 180.0},
};

double cd_first(const Stencil& st, double x, double h) {
  double acc = 0.0;
  for (int s = -3; s <= 3; ++s) {
    if (st.first[s + 3] != 0.0) acc += st.first[s + 3] * f(x + s * h);
  }
  return acc / (st.first_div * h);
}

double cd_second(const Stencil& st, double x, double h) {
  double acc = 0.0;
  for (int s = -3; s <= 3; ++s) {
    if (st.second[s + 3] != 0.0) acc += st.second[s + 3] * f(x + s * h);
  }
  return acc / (st.second_div * h * h);
}

// Complex step: f(x + i h) = f(x) + i h f'(x) - h^2/2 f''(x) - ..., so f' ~= Im f(x + i h) / h.
double complex_step_first(double x, double h) { return std::imag(f(std::complex<double>(x, h))) / h; }

// Dual step (paper Eq. 20-22): f(x + h eps) = f(x) + h f'(x) eps exactly.
double dual_step_first(double x, double h) {
  sens::Dual<1> xd(x);
  xd.d[0] = h;
  return f(xd).d[0] / h;
}

// Hyper-dual step (paper Eq. 29 and 32): the eps1 eps2 part of f(x + h eps1 + h eps2) is h^2 f''.
double hyper_dual_second(double x, double h) { return f(sens::HyperPair(x, h, h, 0.0)).e12 / (h * h); }

double rel_err(double approx, double ref) { return std::abs(approx - ref) / std::abs(ref); }

// Steps 10^(-k / per_decade) from 1e-1 down to 10^(-last_exp).
std::vector<double> steps(int per_decade, int last_exp) {
  std::vector<double> h;
  for (int k = per_decade; k <= last_exp * per_decade; ++k)
    h.push_back(std::pow(10.0, -static_cast<double>(k) / per_decade));
  return h;
}

std::string num(double v) { return std::isnan(v) ? std::string("NaN") : fmt::format("{:.6e}", v); }

// ---------------------------------------------------------------------------------------------
// (b), (c) The trajectory study.
// ---------------------------------------------------------------------------------------------
using sens_bench::k_mu;

using sens_bench::seed_state;

// Max |a - b| / max |b|, the `sens validate` metric.
constexpr auto rel_diff = [](const std::vector<double>& a, const std::vector<double>& b) {
  return sens::max_relative_difference(a, b);
};

struct Trajectory : sens_bench::CpuBackends {
  const sens::Dynamics& dynamics = sens_in_tree::model("two_body");
  sens::Problem problem;

  Trajectory() {
    problem.x0 = seed_state();
    problem.t0 = 0.0;
    problem.tf = 4.25 * 86400.0;
    problem.integrator.rtol = 1e-14;
    problem.integrator.atol = 1e-14;
  }

  // The result of `backend` at `order` with `options`; an Error (e.g. a perturbed run that fails)
  // gives an empty result, written as NaN.
  sens::Result run(const sens::SensitivityBackend& backend, int order,
                   std::map<std::string, std::string> options) const {
    sens::Problem p = problem;
    p.order = order;
    p.options = std::move(options);
    try {
      return sens::propagate(dynamics, backend, p);
    } catch (const sens::Error& e) {
      std::cerr << "  " << backend.name() << ": " << e.what() << "\n";
      return {};
    }
  }
};

// Where each curve reaches its smallest error, for the summary.
struct Best {
  double err = INFINITY, h = 0.0;
  void add(double e, double step) {
    if (e < err) {
      err = e;
      h = step;
    }
  }
};

std::string best_line(const std::string& label, const Best& b) {
  return fmt::format("| {} | {:.2e} | {:.0e} |\n", label, b.err, b.h);
}

using sens_bench::take_flag;

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    std::cerr << "usage: sens_accuracy_study OUT_DIR [--x0=X] [--stt-min-exp=K] [--no-stt]\n";
    return 2;
  }
  const std::filesystem::path out = argv[1];
  // The evaluation point of the paper's f(x) = 1/x^2 study: the paper's text does not print it
  // (it is only in the figures). x = 1 puts the central differences' best steps within a decade
  // of where the text says the errors start to grow (CD7 ~1e-2, CD5 ~1e-4, CD3 ~1e-5); every
  // error here depends on h/x only, so another point shifts the curves along h. --x0 changes it.
  std::string x0_arg = "1", stt_min_arg = "8";
  bool with_stt = true;
  for (int i = 2; i < argc; ++i) {
    if (take_flag(argv[i], "--x0", x0_arg) || take_flag(argv[i], "--stt-min-exp", stt_min_arg)) continue;
    if (std::strcmp(argv[i], "--no-stt") == 0) {
      with_stt = false;
      continue;
    }
    std::cerr << "sens_accuracy_study: unknown argument '" << argv[i] << "'\n";
    return 2;
  }
  const double x0 = std::stod(x0_arg);
  const int stt_min_exp = std::stoi(stt_min_arg);
  if (!(x0 != 0.0 && std::isfinite(x0)) || stt_min_exp < 1 || stt_min_exp > 20) {
    std::cerr << "sens_accuracy_study: --x0 must be finite and nonzero, --stt-min-exp in [1, 20]\n";
    return 2;
  }
  std::filesystem::create_directories(out);
  std::ostringstream summary;
  summary << "# Derivative-accuracy study\n\nProduced by `bench/run_accuracy.sh` (sens_accuracy_study). "
             "Error: relative, |approx - ref| / |ref| for the scalar study and max |a - b| / max |b| over "
             "the matrix / tensor for the trajectory study. Each table lists the smallest error a method "
             "reaches over the step grid and the step where it does.\n\n";

  // (a) f(x) = 1/x^2.
  const double d1_ref = -2.0 / (x0 * x0 * x0), d2_ref = 6.0 / (x0 * x0 * x0 * x0);
  {
    std::ofstream o1(out / "scalar_first.csv"), o2(out / "scalar_second.csv");
    o1 << "h,cd3,cd5,cd7,complex_step,dual_step\n";
    o2 << "h,cd3,cd5,cd7,hyper_dual\n";
    Best b1[5], b2[4];
    for (double h : steps(4, 20)) {
      double e1[5], e2[4];
      for (int s = 0; s < 3; ++s) {
        e1[s] = rel_err(cd_first(k_stencils[s], x0, h), d1_ref);
        e2[s] = rel_err(cd_second(k_stencils[s], x0, h), d2_ref);
      }
      e1[3] = rel_err(complex_step_first(x0, h), d1_ref);
      e1[4] = rel_err(dual_step_first(x0, h), d1_ref);
      e2[3] = rel_err(hyper_dual_second(x0, h), d2_ref);
      o1 << num(h);
      for (int k = 0; k < 5; ++k) {
        o1 << "," << num(e1[k]);
        b1[k].add(e1[k], h);
      }
      o1 << "\n";
      o2 << num(h);
      for (int k = 0; k < 4; ++k) {
        o2 << "," << num(e2[k]);
        b2[k].add(e2[k], h);
      }
      o2 << "\n";
    }
    summary << fmt::format("## f(x) = 1/x^2 at x = {:g} (the paper's Figures 2 and 3)\n\n", x0);
    summary << "| first derivative | smallest error | at h |\n|---|---:|---:|\n";
    const char* n1[] = {"CD3", "CD5", "CD7", "complex step", "dual step"};
    for (int k = 0; k < 5; ++k) summary << best_line(n1[k], b1[k]);
    summary << "\n| second derivative | smallest error | at h |\n|---|---:|---:|\n";
    const char* n2[] = {"CD3", "CD5", "CD7", "hyper-dual step"};
    for (int k = 0; k < 4; ++k) summary << best_line(n2[k], b2[k]);
    summary << "\n";
    std::cout << "scalar study written (x = " << x0 << ")\n";
  }

  // (b) The STM of the seed orbit against `dual`.
  Trajectory tr;
  const sens::Result ref1 = tr.run(tr.dual, 1, {});
  const double var1 = rel_diff(tr.run(tr.variational, 1, {}).stm, ref1.stm);
  const double hyp1 = rel_diff(tr.run(tr.hyperdual, 1, {}).stm, ref1.stm);
  {
    std::ofstream o(out / "stm.csv");
    o << "h,cd3,cd5,cd7,complex_step,variational,hyperdual\n";
    Best b[4];
    for (double h : steps(2, 20)) {
      const std::string hs = fmt::format("{:.17g}", h);
      double e[4];
      for (int s = 0; s < 3; ++s) {
        const auto r = tr.run(tr.finite_difference, 1,
                              {{"stencil", std::to_string(k_stencils[s].points)}, {"step", hs}, {"mesh", "frozen"}});
        e[s] = rel_diff(r.stm, ref1.stm);
      }
      e[3] = rel_diff(tr.run(tr.complex_step, 1, {{"step", hs}}).stm, ref1.stm);
      o << num(h);
      for (int k = 0; k < 4; ++k) {
        o << "," << num(e[k]);
        if (!std::isnan(e[k])) b[k].add(e[k], h);
      }
      o << "," << num(var1) << "," << num(hyp1) << "\n";
      std::cout << "STM h = " << hs << " done\n" << std::flush;
    }
    summary << fmt::format("## STM of the seed orbit, 4.25 days, against `dual` ({} steps)\n\n", ref1.steps);
    summary << "| method | smallest error | at step |\n|---|---:|---:|\n";
    const char* n[] = {"finite-difference CD3", "finite-difference CD5", "finite-difference CD7", "complex-step"};
    for (int k = 0; k < 4; ++k) summary << best_line(n[k], b[k]);
    summary << fmt::format("| variational (exact) | {:.2e} | - |\n| hyperdual (exact) | {:.2e} | - |\n\n", var1, hyp1);
  }

  // (c) The STT against `hyperdual` (vector).
  if (with_stt) {
    const sens::Result ref2 = tr.run(tr.hyperdual, 2, {{"mode", "vector"}});
    const double var2 = rel_diff(tr.run(tr.variational, 2, {}).stt, ref2.stt);
    const double pairs2 = rel_diff(tr.run(tr.hyperdual, 2, {{"mode", "pairs"}}).stt, ref2.stt);
    std::ofstream o(out / "stt.csv");
    o << "h,cd3,cd5,cd7,variational,hyperdual_pairs\n";
    Best b[3];
    for (double h : steps(1, stt_min_exp)) {
      const std::string hs = fmt::format("{:.17g}", h);
      double e[3];
      for (int s = 0; s < 3; ++s) {
        const auto r = tr.run(tr.finite_difference, 2,
                              {{"stencil", std::to_string(k_stencils[s].points)}, {"step", hs}, {"mesh", "frozen"}});
        e[s] = rel_diff(r.stt, ref2.stt);
      }
      o << num(h);
      for (int k = 0; k < 3; ++k) {
        o << "," << num(e[k]);
        if (!std::isnan(e[k])) b[k].add(e[k], h);
      }
      o << "," << num(var2) << "," << num(pairs2) << "\n";
      std::cout << "STT h = " << hs << " done\n" << std::flush;
    }
    summary << "## STT of the seed orbit, 4.25 days, against `hyperdual` (mode=vector)\n\n";
    summary << "| method | smallest error | at step |\n|---|---:|---:|\n";
    const char* n[] = {"finite-difference CD3", "finite-difference CD5", "finite-difference CD7"};
    for (int k = 0; k < 3; ++k) summary << best_line(n[k], b[k]);
    summary << fmt::format("| variational (exact) | {:.2e} | - |\n| hyperdual mode=pairs (exact) | {:.2e} | - |\n\n",
                           var2, pairs2);
  }
  std::ofstream(out / "summary.md") << summary.str();
  std::cout << summary.str();
  return 0;
}
