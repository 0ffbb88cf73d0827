// The per-step work of the `parallel` backend on one thread, in units of the state step it rides
// on: the per-step maps (stepwise::step_map1/2 through the model plugin's virtual rhs) and the
// chunk products (compose_map, the GPU's entry-by-entry arithmetic, against compose_map_fixed,
// the host's vectorisable loop order with the same bits). With k workers that keep up, `parallel`
// costs about max(1, work / k) times the state-only run, so "work / state step" below is the
// number that decides whether the <= 2 target of the seed orbit can be met on a given host.
//
// Usage: sens_stepwise_bench [--days D] [--repeat N]   (default: 17 days of the seed orbit, 7)
// Prints medians of N timings (each over the whole recorded mesh, one thread).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sens/backends/stepwise_host.hpp>
#include <sens/backends/variational.hpp>
#include <sens/elements.hpp>
#include <sens/engine.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <string>
#include <vector>

namespace {

template <class F>
double median_seconds(int repeat, F&& f) {
  std::vector<double> s;
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(s.begin(), s.end());
  return s[s.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  double days = 17.0;
  int repeat = 7;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--days" && i + 1 < argc)
      days = std::atof(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: sens_stepwise_bench [--days D] [--repeat N]\n");
      return 2;
    }
  }
  const sens::Dynamics& model = sens_in_tree::model("two_body");
  constexpr double deg = 3.14159265358979323846 / 180.0;
  const auto x0 = sens::elements_to_cartesian({8300.0, 0.49, 35 * deg, 20 * deg, 9 * deg, 0.0}, 398600.4418);
  sens::Problem p;
  p.x0.assign(x0.begin(), x0.end());
  p.tf = days * 86400.0;
  p.order = 0;
  p.integrator.rtol = p.integrator.atol = 1e-14;
  const std::vector<double> mu = sens::default_parameters(model);
  const auto var_owner = sens::backends::variational::create();
  const sens::SensitivityBackend& var = *var_owner;

  // The mesh (t_j, h_j, x_j) of the state integration, as `parallel` records it.
  const int n = 6;
  sens::stepwise::StepRecords rec;
  rec.n = n;
  {
    struct F {
      const sens::Dynamics& d;
      const double* p;
      void operator()(double t, const double* x, double* dx) const { d.rhs(t, x, nullptr, p, dx); }
    } f{model, mu.data()};
    auto obs = [&](double tj, double hj, const double* xj, const double*) { rec.push(tj, hj, xj); };
    std::vector<double> x(p.x0);
    sens::IntegratorWorkspace<double> ws(n);
    (void)sens::integrate_adaptive(f, n, n, p.t0, p.tf, x.data(), p.integrator, ws, obs);
  }
  const long steps = rec.size();

  const double t_state = median_seconds(repeat, [&] { (void)sens::propagate(model, var, p); }) / steps;
  std::printf("seed orbit, %g days, %ld steps, one thread; medians of %d runs\n", days, steps, repeat);
  std::printf("  %-44s %9.3f us\n", "state step (variational, order 0)", 1e6 * t_state);

  volatile double sink = 0.0;
  for (int order : {1, 2}) {
    const int ms = sens::map_size(n, order);
    std::vector<double> maps(static_cast<std::size_t>(steps) * ms), acc(ms), next(ms);
    const double t_map =
        median_seconds(repeat,
                       [&] {
                         for (long j = 0; j < steps; ++j)
                           sens::stepwise::step_map_cpu<6>(model, order, rec.t[j], rec.h[j], rec.x.data() + j * n,
                                                           nullptr, mu.data(), maps.data() + j * ms);
                       }) /
        steps;
    auto fold = [&](auto compose) {
      return median_seconds(repeat,
                            [&] {
                              std::copy(maps.begin(), maps.begin() + ms, acc.begin());
                              for (long j = 1; j < steps;
                                   ++j) {  // the left factor from cache, as in `parallel`'s chunks
                                compose(maps.data() + (j % 16) * ms, acc.data(), next.data());
                                acc.swap(next);
                              }
                              sink = sink + acc[0];
                            }) /
             steps;
    };
    const double t_entry =
        fold([&](const double* b, const double* a, double* o) { sens::compose_map(n, order, b, a, o); });
    const double t_fixed =
        fold([&](const double* b, const double* a, double* o) { sens::compose_map_fixed<6>(order, b, a, o); });
    const double work = t_map + t_fixed;
    std::printf("  order %d %-36s %9.3f us  (%.1f state steps)\n", order, "step map", 1e6 * t_map, t_map / t_state);
    std::printf("  order %d %-36s %9.3f us\n", order, "compose_map (entry functions)", 1e6 * t_entry);
    std::printf("  order %d %-36s %9.3f us  (%.2fx faster)\n", order, "compose_map_fixed<6>", 1e6 * t_fixed,
                t_entry / t_fixed);
    std::printf("  order %d %-36s %9.3f us  (%.1f state steps)\n", order, "work per step (map + fixed compose)",
                1e6 * work, work / t_state);
  }
  return 0;  // (the volatile sink keeps the folds from being optimised away)
}
