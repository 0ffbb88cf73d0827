// The C++ side of bench/python_batch_bench.py: sens::propagate_batch on the rows of a binary file,
// timed around the call, the plugins loaded by name through the registry as the Python package
// loads them.
//
//   sens_batch_driver MODEL BACKEND ORDER TOF THREADS X0_FILE OUT_FILE [REPEAT]
//
// X0_FILE holds N x n doubles (native byte order, row-major); OUT_FILE receives xf then, for
// ORDER >= 1, the STMs, each N x ... doubles, so that the caller can check the bits against its own
// run. Prints one line: "rows N seconds S" with the best of REPEAT calls.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sens/batch.hpp>
#include <sens/error.hpp>
#include <sens/plugin/registry.hpp>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 8) {
    std::cerr << "usage: sens_batch_driver MODEL BACKEND ORDER TOF THREADS X0_FILE OUT_FILE [REPEAT]\n";
    return 2;
  }
  try {
    const sens::Registry reg;
    const auto model = reg.load_model(argv[1]);
    const auto backend = reg.load_backend(argv[2]);
    const int order = std::atoi(argv[3]);
    const double tof = std::strtod(argv[4], nullptr);
    sens::BatchOptions options;
    options.threads = std::atoi(argv[5]);
    const int repeat = argc > 8 ? std::max(1, std::atoi(argv[8])) : 1;
    const int n = model->state_dim();

    std::ifstream in(argv[6], std::ios::binary | std::ios::ate);
    if (!in) throw sens::Error(sens::ErrorKind::invalid_input, std::string("cannot read ") + argv[6]);
    const auto bytes = static_cast<std::size_t>(in.tellg());
    in.seekg(0);
    std::vector<double> x0(bytes / sizeof(double), 0.0);
    in.read(reinterpret_cast<char*>(x0.data()), static_cast<std::streamsize>(bytes));
    const std::size_t rows = x0.size() / static_cast<std::size_t>(n);

    std::vector<sens::Problem> problems(rows);
    for (std::size_t i = 0; i < rows; ++i) {
      sens::Problem& p = problems[i];
      p.x0.assign(x0.begin() + static_cast<std::ptrdiff_t>(i * n),
                  x0.begin() + static_cast<std::ptrdiff_t>((i + 1) * n));
      p.params = sens::default_parameters(*model);
      p.t0 = 0.0;
      p.tf = 0.0 + tof;
      p.order = order;
    }
    double best = 1e300;
    std::vector<sens::Result> results;
    for (int r = 0; r < repeat; ++r) {
      const auto start = std::chrono::steady_clock::now();
      results = sens::propagate_batch(*model, *backend, problems, options);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::ofstream out(argv[7], std::ios::binary);
    for (const auto& r : results)
      out.write(reinterpret_cast<const char*>(r.xf.data()), static_cast<std::streamsize>(r.xf.size() * sizeof(double)));
    if (order >= 1) {
      for (const auto& r : results)
        out.write(reinterpret_cast<const char*>(r.stm.data()),
                  static_cast<std::streamsize>(r.stm.size() * sizeof(double)));
    }
    std::printf("rows %zu seconds %.6f\n", rows, best);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "sens_batch_driver: error: " << e.what() << "\n";
    return 1;
  }
}
