// sens_batch_bench: throughput (trajectories per second) of sens::propagate_batch for one
// revolution of the seed orbit (GPU paper Table 1) at rtol = atol = 1e-14, each row a perturbed
// initial state (up to 1 km and 1 m/s), at order 1 (`dual`) and order 2 (`hyperdual`), against
// the number of CPU threads; and, when the `cuda` plugin loads and its batch runs (a GPU is
// present), the GPU batch beside the CPU batch on all cores, with the largest relative difference
// between the two over the batch.
//
//   sens_batch_bench [--sizes=1000,10000] [--threads=1,2,...] [--orders=1,2] [--revolutions=1]
//                    [--repeat=3] [--gpu=auto|off] [--gpu-kernels=group,thread] [--csv=PATH]
//
// Backends are loaded as plugins (the build tree's, or SENS_PLUGIN_PATH), as `sens` does. Each
// time is the best of --repeat runs. Prints a table (markdown) and writes CSV.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sens/batch.hpp>
#include <sens/compare.hpp>
#include <sens/error.hpp>
#include <sens/plugin/registry.hpp>
#include <string>
#include <thread>
#include <vector>

#include "bench_support.hpp"

namespace {

std::vector<long> parse_list(const std::string& text, const char* what) {
  std::vector<long> out;
  std::size_t start = 0;
  for (;;) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || v < 1) {
      std::fprintf(stderr, "sens_batch_bench: %s: '%s' is not a positive integer\n", what, item.c_str());
      std::exit(2);
    }
    out.push_back(v);
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

std::vector<sens::Problem> problems(std::size_t rows, int order, double revolutions) {
  const std::vector<double> x0 = sens_bench::seed_state();
  const double a = 8300.0;
  const double period = 2.0 * std::numbers::pi * std::sqrt(a * a * a / sens_bench::k_mu);
  std::vector<sens::Problem> out(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    sens::Problem& p = out[i];
    p.x0 = x0;
    for (std::size_t k = 0; k < 6; ++k)
      p.x0[k] += (k < 3 ? 1.0 : 1e-3) * std::sin(1.0 + static_cast<double>(7 * i + 3 * k) * 0.37);
    p.tf = revolutions * period;
    p.order = order;
    p.integrator.rtol = p.integrator.atol = 1e-14;
  }
  return out;
}

struct Timing {
  double seconds = 0.0;
  std::vector<sens::Result> results;
};

Timing best_of(int repeat, const sens::Dynamics& d, const sens::SensitivityBackend& b,
               const std::vector<sens::Problem>& rows, int threads) {
  Timing best;
  best.seconds = INFINITY;
  for (int r = 0; r < repeat; ++r) {
    sens::BatchOptions o;
    o.threads = threads;
    const auto start = std::chrono::steady_clock::now();
    auto results = sens::propagate_batch(d, b, rows, o);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (s < best.seconds) {
      best.seconds = s;
      best.results = std::move(results);
    }
  }
  return best;
}

// max over rows and arrays (xf, stm, stt) of |gpu - cpu|_max / |cpu|_max (sens validate's metric;
// NaN when a difference is NaN, +inf for a failed row or different sizes).
double max_relative_difference(const std::vector<sens::Result>& gpu, const std::vector<sens::Result>& cpu) {
  double worst = 0.0;
  for (std::size_t i = 0; i < cpu.size(); ++i) {
    if (!gpu[i].ok() || !cpu[i].ok()) return INFINITY;
    for (const auto q : {&sens::Result::xf, &sens::Result::stm, &sens::Result::stt}) {
      const double d = sens::max_relative_difference(gpu[i].*q, cpu[i].*q);
      if (!(d <= worst)) worst = d;  // keeps a NaN
    }
  }
  return worst;
}

std::size_t failures(const std::vector<sens::Result>& rs) {
  return static_cast<std::size_t>(std::count_if(rs.begin(), rs.end(), [](const sens::Result& r) { return !r.ok(); }));
}

}  // namespace

int main(int argc, char** argv) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string sizes_text = "1000", threads_text, orders_text = "1,2", revolutions_text = "1", repeat_text = "3",
              gpu = "auto", csv_path = "batch_bench.csv", kernels_text = "group,thread";
  for (int a = 1; a < argc; ++a) {
    if (sens_bench::take_flag(argv[a], "--sizes", sizes_text) ||
        sens_bench::take_flag(argv[a], "--threads", threads_text) ||
        sens_bench::take_flag(argv[a], "--orders", orders_text) ||
        sens_bench::take_flag(argv[a], "--revolutions", revolutions_text) ||
        sens_bench::take_flag(argv[a], "--repeat", repeat_text) || sens_bench::take_flag(argv[a], "--gpu", gpu) ||
        sens_bench::take_flag(argv[a], "--csv", csv_path) ||
        sens_bench::take_flag(argv[a], "--gpu-kernels", kernels_text))
      continue;
    std::fprintf(stderr, "sens_batch_bench: unknown argument '%s' (see the header of bench/batch_bench.cpp)\n",
                 argv[a]);
    return 2;
  }
  if (threads_text.empty()) {
    for (int t = 1; t <= cores; t *= 2) {
      if (!threads_text.empty()) threads_text += ',';
      threads_text += std::to_string(t);
    }
    if ((cores & (cores - 1)) != 0) {
      threads_text += ',';
      threads_text += std::to_string(cores);
    }
  }
  const auto sizes = parse_list(sizes_text, "--sizes");
  const auto thread_counts = parse_list(threads_text, "--threads");
  const auto orders = parse_list(orders_text, "--orders");
  std::vector<std::string> gpu_kernels;  // the cuda backend's batch_kernel values to time
  for (std::size_t start = 0; start <= kernels_text.size();) {
    const auto comma = kernels_text.find(',', start);
    gpu_kernels.push_back(kernels_text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  const double revolutions = std::strtod(revolutions_text.c_str(), nullptr);
  const int repeat = static_cast<int>(parse_list(repeat_text, "--repeat").front());
  if (!(revolutions > 0.0)) {
    std::fprintf(stderr, "sens_batch_bench: --revolutions must be positive\n");
    return 2;
  }

  try {
    const sens::Registry reg;
    const auto d = reg.load_model("two_body");
    std::shared_ptr<sens::SensitivityBackend> cuda;
    std::string cuda_note = "off (--gpu=off)";
    if (gpu != "off") {
      try {
        cuda = reg.load_backend("cuda");
        cuda_note = "loaded";
      } catch (const sens::Error& e) {
        cuda_note = fmt::format("not loaded: {}", e.what());
      }
    }
    std::ofstream csv(csv_path);
    csv << "order,backend,trajectories,threads,seconds,trajectories_per_second,speedup_vs_1_thread,"
           "max_rel_diff_vs_cpu,failed\n";
    fmt::print(
        "# sens_batch_bench: {} revolution(s) of the seed orbit, rtol = atol = 1e-14, best of {}; {} cores; "
        "cuda {}\n\n",
        revolutions, repeat, cores, cuda_note);
    fmt::print(
        "| order | backend | trajectories | threads | seconds | trajectories/s | speedup vs 1 thread | max rel. "
        "diff vs CPU |\n|---|---|---|---|---|---|---|---|\n");
    for (long order : orders) {
      const auto b = reg.load_backend(order == 1 ? "dual" : "hyperdual");
      for (long n : sizes) {
        const auto rows = problems(static_cast<std::size_t>(n), static_cast<int>(order), revolutions);
        double one_thread = 0.0;
        std::vector<sens::Result> reference;  // the CPU batch on the most threads
        for (long t : thread_counts) {
          const Timing tm = best_of(repeat, *d, *b, rows, static_cast<int>(t));
          const double rate = static_cast<double>(n) / tm.seconds;
          if (t == thread_counts.front()) one_thread = tm.seconds;
          const double speedup = one_thread / tm.seconds;
          fmt::print("| {} | {} | {} | {} | {:.4f} | {:.1f} | {:.2f} | |\n", order, b->name(), n, t, tm.seconds, rate,
                     speedup);
          csv << fmt::format("{},{},{},{},{:.6g},{:.6g},{:.4g},,{}\n", order, b->name(), n, t, tm.seconds, rate,
                             speedup, failures(tm.results));
          reference = tm.results;
        }
        if (!cuda || !cuda->computes(static_cast<int>(order))) continue;
        for (const std::string& kernel : gpu_kernels) {
          auto gpu_rows = rows;
          for (auto& p : gpu_rows) p.options["batch_kernel"] = kernel;
          const std::string label = "cuda " + kernel;
          try {
            auto warm =
                problems(std::min<std::size_t>(64, static_cast<std::size_t>(n)), static_cast<int>(order), revolutions);
            for (auto& p : warm) p.options["batch_kernel"] = kernel;
            (void)best_of(1, *d, *cuda, warm, cores);  // warm-up: the context, the module
            const Timing tm = best_of(repeat, *d, *cuda, gpu_rows, cores);
            const double rate = static_cast<double>(n) / tm.seconds;
            const double diff = max_relative_difference(tm.results, reference);
            double steps = 0.0;
            for (const auto& r : tm.results) steps += static_cast<double>(r.steps);
            const double ns_per_step = 1e9 * tm.seconds / std::max(1.0, steps);
            fmt::print("| {} | {} | {} | GPU | {:.4f} | {:.1f} | | {:.3g} | {:.2f} ns/step |\n", order, label, n,
                       tm.seconds, rate, diff, ns_per_step);
            csv << fmt::format("{},{},{},gpu,{:.6g},{:.6g},,{:.3g},{}\n", order, label, n, tm.seconds, rate, diff,
                               failures(tm.results));
          } catch (const sens::Error& e) {
            fmt::print("| {} | {} | {} | GPU | failed: {} | | | |\n", order, label, n, e.what());
          }
        }
      }
    }
    fmt::print("\nCSV: {}\n", csv_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sens_batch_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
