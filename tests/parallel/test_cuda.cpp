// The `cuda` backend: NVRTC compiles every model's kernels (no device needed), a clear error
// without a device, and on a device: agreement with dual / hyper-dual / variational to rounding
// on every model, sub-trajectory boundaries, 100 revolutions of the seed orbit, and a CPU/GPU diff
// of the per-step maps on random states.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sens/backends/cuda.hpp>
#include <sens/backends/dual.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/backends/parallel.hpp>
#include <sens/backends/stepwise_host.hpp>
#include <sens/backends/variational.hpp>
#include <sens/integrator/methods.hpp>
#include <sens/model_adapter.hpp>
#include <sens_in_tree/in_tree.hpp>

#include "cuda_cases.hpp"
#include "sens_test/forwarding_dynamics.hpp"
#include "sens_test/owned_backend.hpp"
#include "sens_test/temp_dir.hpp"
#include "sens_test/test_model.hpp"

namespace {

using namespace sens_test;

// Every model at order 1 and two_body at order 2 (cuda_cases.hpp).
TEST(CudaNvrtc, CompilesTheKernelsOfEveryModelForSm90WithoutADevice) {
  compile_every_model_for_sm90(sens::backends::cuda::compile_only, [](const Case& c, int order, long size,
                                                                      const std::string& log) {
    std::cout << "[ nvrtc ] " << c.name << " order " << order << ": cubin " << size << " bytes; ptxas: " << log << "\n";
  });
}

// The kernels for Verner 9(8): the generated source selects its tableau (SENS_CUDA_METHOD 1), so
// the module has another source and cache name than RK8(7)13M's, and it compiles (two_body at
// order 1; every model and order with SENS_TEST_NVRTC_ALL=1).
TEST(CudaNvrtc, CompilesTheVerner98Kernels) {
  for (const auto& c : all_cases()) {
    const std::string src = sens::backends::cuda::kernel_source(*c.dynamics, 1, sens::Method::verner98);
    EXPECT_NE(src.find("#define SENS_CUDA_METHOD 1"), std::string::npos) << c.name;
    EXPECT_NE(sens::backends::cuda::kernel_source(*c.dynamics, 1).find("#define SENS_CUDA_METHOD 0"), std::string::npos)
        << c.name;
  }
  compile_every_model_for_sm90(
      sens::backends::cuda::compile_only,
      [](const Case& c, int order, long size, const std::string& log) {
        std::cout << "[ nvrtc verner98 ] " << c.name << " order " << order << ": cubin " << size
                  << " bytes; ptxas: " << log << "\n";
      },
      sens::Method::verner98);
}

// With SENS_CUDA_PRECOMPILE=<arch> set, fills the on-disk module cache ($SENS_CACHE_DIR) for every
// model (cuda_cases.hpp).
TEST(CudaNvrtc, PopulateCacheWhenAsked) {
  const char* arch = std::getenv("SENS_CUDA_PRECOMPILE");
  if (arch == nullptr) GTEST_SKIP() << "set SENS_CUDA_PRECOMPILE=90 to fill the module cache";
  populate_module_cache(sens::backends::cuda::compile_only, arch);
}

TEST(CudaNvrtc, ACompileErrorShowsTheLog) {
  const std::string bad = "#include <sens/model.hpp>\nnamespace bad { struct M { this is not C++; }; }\n";
  auto d = std::make_shared<sens_test::ResourcedDynamics>(sens_in_tree::model_ptr("two_body"), bad, "bad::M");
  try {
    (void)sens::backends::cuda::compile_only(*d, 1, 90);
    FAIL() << "expected an NVRTC error";
  } catch (const sens::Error& e) {
    EXPECT_EQ(e.kind(), sens::ErrorKind::device);
    EXPECT_NE(std::string(e.what()).find("NVRTC log"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("this is not"), std::string::npos) << e.what();
  }
}

// The kernels take at most SENS_MAX_WIDTH derivative directions: a wider model (NineStates,
// cuda_cases.hpp) is refused with Error(unsupported) naming the limit, before any device or
// compiler is asked (`parallel` takes any width: test_parallel_wide.cpp).
TEST(CudaNvrtc, RefusesWidthsAboveTheKernelsLimit) {
  const sens::ModelDynamics<NineStates> nine("struct NineStates {};", "NineStates");
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  sens::Problem p;
  p.x0.assign(9, 1.0);
  p.tf = 1.0;
  for (int order : {1, 2}) {
    p.order = order;
    for (int how = 0; how < 2; ++how) {
      try {
        if (how == 0) {
          (void)sens::backends::cuda::compile_only(nine, order, 90);
        } else {
          (void)sens::propagate(nine, cuda, p);
        }
        ADD_FAILURE() << "expected Error(unsupported), order " << order;
      } catch (const sens::Error& e) {
        EXPECT_EQ(e.kind(), sens::ErrorKind::unsupported) << e.what();
        EXPECT_NE(std::string(e.what()).find("must be in the [1, 8] range, but model 'nine_states' has 9"),
                  std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("at most SENS_MAX_WIDTH = 8"), std::string::npos) << e.what();
      }
    }
  }
}

// The on-disk module cache: a compile writes one complete cubin under $SENS_CACHE_DIR/cuda
// (through a temporary file renamed into place: none is left behind), the next compile reads it,
// a cubin that cannot be written whole is not cached, and a cache folder that cannot be created
// is skipped, not an error.
TEST(CudaNvrtc, TheModuleCacheIsWrittenWholeAndRead) {
  const sens_test::TempDir dir;
  const char* old = std::getenv("SENS_CACHE_DIR");
  const std::string saved = old ? old : "";
  const Case c = all_cases()[0];
  ::setenv("SENS_CACHE_DIR", dir.path().c_str(), 1);
  const long size = sens::backends::cuda::compile_only(*c.dynamics, 1, 90);
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir / "cuda")) files.push_back(e.path().filename());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].size(), 16 + 6) << files[0];  // <64-bit hash in hex>.cubin
  EXPECT_EQ(files[0].substr(16), ".cubin");
  EXPECT_EQ(static_cast<long>(std::filesystem::file_size(dir / "cuda" / files[0])), size);
  EXPECT_EQ(sens::backends::cuda::compile_only(*c.dynamics, 1, 90), size);  // from the cache
  // A cubin that cannot be written whole (files limited to 4 KB, as on a full disk) leaves no
  // entry behind: a truncated one would be read back as the module from then on.
  const sens_test::TempDir small;
  ::setenv("SENS_CACHE_DIR", small.path().c_str(), 1);
  {
    struct sigaction ignore {
    }, previous{};
    ignore.sa_handler = SIG_IGN;
    ::sigaction(SIGXFSZ, &ignore, &previous);  // write() then fails with EFBIG instead of a signal
    rlimit lim{}, saved_lim{};
    ::getrlimit(RLIMIT_FSIZE, &saved_lim);
    lim = saved_lim;
    lim.rlim_cur = 4096;
    ::setrlimit(RLIMIT_FSIZE, &lim);
    long limited = 0;
    try {
      limited = sens::backends::cuda::compile_only(*c.dynamics, 1, 90);
    } catch (...) {
      ::setrlimit(RLIMIT_FSIZE, &saved_lim);
      throw;
    }
    ::setrlimit(RLIMIT_FSIZE, &saved_lim);
    ::sigaction(SIGXFSZ, &previous, nullptr);
    EXPECT_EQ(limited, size);
    EXPECT_EQ(small.entries(), std::vector<std::string>{"cuda"});
    EXPECT_TRUE(std::filesystem::is_empty(small / "cuda")) << "a partial cubin was left in the cache";
  }
  std::ofstream(dir / "not_a_folder").put('x');  // a file where the cache folder would be
  ::setenv("SENS_CACHE_DIR", (dir / "not_a_folder").c_str(), 1);
  EXPECT_EQ(sens::backends::cuda::compile_only(*c.dynamics, 1, 90), size);
  if (old) {
    ::setenv("SENS_CACHE_DIR", saved.c_str(), 1);
  } else {
    ::unsetenv("SENS_CACHE_DIR");
  }
}

TEST(CudaNoDevice, PropagateSaysThatNoDeviceIsPresent) {
  std::string why;
  if (sens::backends::cuda::device_available(&why)) GTEST_SKIP() << "a device is present";
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  const Case c = all_cases()[0];
  try {
    (void)sens::propagate(*c.dynamics, cuda, problem_for(c, 1));
    FAIL() << "expected Error(device)";
  } catch (const sens::Error& e) {
    EXPECT_EQ(e.kind(), sens::ErrorKind::device);
    EXPECT_NE(std::string(e.what()).find("no CUDA device"), std::string::npos) << e.what();
    std::cout << "[ message ] " << e.what() << "\n";
  }
}

void expect_cuda_agrees_with_dual_and_variational(sens::Method method) {
  SENS_REQUIRE_DEVICE();
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  const sens_test::OwnedBackend var{sens::backends::variational::create()};
  for (const auto& c : all_cases()) {
    for (int order : {1, 2}) {
      auto p = problem_for(c, order);
      p.integrator.method = method;
      const auto ref = sens::propagate(*c.dynamics, forward_mode_backend(order), p);
      const auto rv = sens::propagate(*c.dynamics, var, p);
      p.options = {{"nsub", "32"}, {"block", "64"}};
      const auto rc = sens::propagate(*c.dynamics, cuda, p);
      expect_same(rc, ref, 1e-11, c.name + " order " + std::to_string(order) + " vs dual/hyperdual");
      expect_same(rc, rv, 1e-11, c.name + " order " + std::to_string(order) + " vs variational");
      for (const auto& d : rc.diagnostics) std::cout << "[ diag ] " << c.name << ": " << d << "\n";
    }
  }
}

TEST(Cuda, AgreesWithDualAndVariationalOnEveryModel) {
  expect_cuda_agrees_with_dual_and_variational(sens::Method::rk87);
}

// IntegratorOptions::method = verner98: the kernels of the Verner tableau re-take the Verner steps.
TEST(Cuda, Verner98AgreesWithDualAndVariationalOnEveryModel) {
  expect_cuda_agrees_with_dual_and_variational(sens::Method::verner98);
}

TEST(Cuda, SubTrajectoryBoundaries) {
  SENS_REQUIRE_DEVICE();
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  const Case c = all_cases()[0];
  for (int order : {1, 2}) {
    auto p = problem_for(c, order);
    const auto ref = sens::propagate(*c.dynamics, forward_mode_backend(order), p);
    const long s = ref.steps;
    for (const long nsub : {16L, 48L, (s / 16) * 16, (s / 16 + 1) * 16, 1L << 20}) {
      for (const std::string block : {"32", "256"}) {
        for (const std::string streams : {"1", "3"}) {
          for (const std::string reduce : {"chunked", "sequential", "tree"}) {
            p.options = {{"nsub", std::to_string(nsub)}, {"block", block}, {"streams", streams}, {"reduce", reduce}};
            expect_same(sens::propagate(*c.dynamics, cuda, p), ref, 1e-11,
                        "order " + std::to_string(order) + " nsub " + std::to_string(nsub) + " block " + block +
                            " streams " + streams + " reduce " + reduce);
          }
        }
      }
    }
    // Short sub-trajectories near the end (tail_nsub), off, one chunk, and longer than nsub.
    for (const std::string tail : {"0", "16", "64", "4096"}) {
      p.options = {{"nsub", "2048"}, {"tail_nsub", tail}};
      expect_same(sens::propagate(*c.dynamics, cuda, p), ref, 1e-11,
                  "order " + std::to_string(order) + " tail_nsub " + tail);
    }
    p.options = {{"tail_nsub", "17"}};
    EXPECT_THROW((void)sens::propagate(*c.dynamics, cuda, p), sens::Error);
    p.tf = 1.0;  // a single step
    p.integrator.initial_step = 1.0;
    p.options = {};
    const auto one = sens::propagate(*c.dynamics, forward_mode_backend(order), p);
    ASSERT_EQ(one.steps, 1);
    expect_same(sens::propagate(*c.dynamics, cuda, p), one, 1e-14, "single step");
  }
}

TEST(Cuda, HundredRevolutionsOfTheSeedOrbit) {
  SENS_REQUIRE_DEVICE();
  const sens_test::OwnedBackend cuda{sens::backends::cuda::create()};
  const Case c = all_cases()[0];
  for (int order : {1, 2}) {
    auto p = problem_for(c, order, 1e-14);
    p.tf = 100 * seed_period();
    const auto ref = sens::propagate(*c.dynamics, forward_mode_backend(order), p);
    const auto rc = sens::propagate(*c.dynamics, cuda, p);
    const double dm = max_rel_diff(rc.stm, ref.stm), dt = order == 2 ? max_rel_diff(rc.stt, ref.stt) : 0.0;
    p.options = {{"reduce", "tree"}};
    const auto rt = sens::propagate(*c.dynamics, cuda, p);
    p.options = {{"reduce", "sequential"}};
    const auto rs = sens::propagate(*c.dynamics, cuda, p);
    std::cout << "[ 100 revs ] order " << order << " steps " << ref.steps << " chunked: stm " << dm << " stt " << dt
              << "; sequential: stm " << max_rel_diff(rs.stm, ref.stm) << " stt "
              << (order == 2 ? max_rel_diff(rs.stt, ref.stt) : 0.0) << "; tree: stm " << max_rel_diff(rt.stm, ref.stm)
              << " stt " << (order == 2 ? max_rel_diff(rt.stt, ref.stt) : 0.0) << "\n";
    for (const auto& d : rc.diagnostics) std::cout << "[ diag ] " << d << "\n";
    // The same discrete map composed in another order: rounding, which every step commits anew, so
    // the bound is validate's, 16 eps per step (14218 steps: 5.1e-11); `dual` itself is a few 1e-12
    // from a quad-precision product on this mesh (docs/gpu.md, "Accuracy").
    const double rounding = 16.0 * 2.220446049250313e-16 * static_cast<double>(ref.steps);
    expect_same(rc, ref, rounding, "100 revolutions, order " + std::to_string(order));
    // The GPU's chunk and fold kernels do the CPU's arithmetic entry by entry, and the default
    // nsub of both backends are multiples of 16, so the chunks are the same: bit for bit `parallel`.
    const sens_test::OwnedBackend par{sens::backends::parallel::create()};
    p.options = {};
    const auto rp = sens::propagate(*c.dynamics, par, p);
    EXPECT_EQ(rc.stm, rp.stm) << "order " << order;
    if (order == 2) {
      EXPECT_EQ(rc.stt, rp.stt);
    }
    p.options = {{"reduce", "sequential"}};
    const auto rps = sens::propagate(*c.dynamics, par, p);
    EXPECT_EQ(rs.stm, rps.stm) << "order " << order << ", reduce=sequential";
  }
}

void expect_per_step_maps_match_the_cpu(sens::Method method) {
  SENS_REQUIRE_DEVICE();
  std::mt19937_64 rng(20261213);
  for (const auto& c : all_cases()) {
    const int n = c.dynamics->state_dim(), w = n + c.dynamics->control_dim();
    std::normal_distribution<double> g(0.0, 1.0);
    // Random states scattered around the initial state (1e-3 relative), random step sizes.
    const long count = 1000;
    std::vector<double> rec;
    const double h0 = c.tof / 200;
    for (long j = 0; j < count; ++j) {
      rec.push_back(c.tof * std::uniform_real_distribution<double>(0, 1)(rng));
      rec.push_back(h0 * std::uniform_real_distribution<double>(0.1, 1.0)(rng));
      for (int i = 0; i < n; ++i) rec.push_back(c.x0[i] * (1 + 1e-3 * g(rng)) + 1e-6 * g(rng));
    }
    for (int order : {1, 2}) {
      std::vector<double> xn_gpu;
      const auto gpu = sens::backends::cuda::device_step_maps(
          *c.dynamics, order, rec, c.u, sens::default_parameters(*c.dynamics), 0, &xn_gpu, method);
      const int ms = sens::map_size(w, order);
      ASSERT_EQ(gpu.size(), static_cast<std::size_t>(count * ms)) << c.name << " order " << order;
      std::vector<double> cpu(gpu.size()), xn_cpu(static_cast<std::size_t>(count) * n);
      for (long j = 0; j < count; ++j)
        sens::dispatch_width(w, [&](auto W) {
          sens::stepwise::step_map_cpu<decltype(W)::value>(
              *c.dynamics, order, rec[j * (n + 2)], rec[j * (n + 2) + 1], &rec[j * (n + 2) + 2], c.u.data(),
              sens::default_parameters(*c.dynamics).data(), &cpu[j * ms], &xn_cpu[j * n], method);
        });
      double worst = 0;
      for (long j = 0; j < count; ++j) {
        const std::vector<double> a(gpu.begin() + j * ms, gpu.begin() + (j + 1) * ms),
            b(cpu.begin() + j * ms, cpu.begin() + (j + 1) * ms);
        worst = nan_max(worst, max_rel_diff(a, b));
      }
      const double xdiff = max_rel_diff(xn_gpu, xn_cpu);
      std::cout << "[ cpu/gpu ] " << sens::to_string(method) << " " << c.name << " order " << order
                << ": max rel diff of per-step maps " << worst << ", of x_next " << xdiff << "\n";
      EXPECT_LE(worst, 1e-13) << c.name << " order " << order;  // NaN (nan_max) fails
      if (c.name == "two_body" || c.name == "two_body_j2" || c.name == "cr3bp") {
        EXPECT_TRUE(near_rel("x_next", xn_gpu, xn_cpu, 0.0))
            << c.name << ": + - * / sqrt only, so the GPU step must equal the CPU step bit for bit";
      } else {
        EXPECT_TRUE(near_rel("x_next", xn_gpu, xn_cpu, 1e-14))
            << c.name;  // the CUDA and glibc sin/cos/exp differ by an ulp or so
      }
    }
  }
}

TEST(Cuda, PerStepMapsMatchTheCpuOnRandomStates) { expect_per_step_maps_match_the_cpu(sens::Method::rk87); }

TEST(Cuda, Verner98PerStepMapsMatchTheCpuOnRandomStates) { expect_per_step_maps_match_the_cpu(sens::Method::verner98); }

}  // namespace
