// What the tests of the `cuda` backend share (test_cuda.cpp: the per-step kernels, test_cuda_batch.cpp:
// the batch kernel): the skip where no device is usable, and the two NVRTC loops over every model,
// which run without a device.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <sens/backends/cuda.hpp>
#include <sens/integrator/methods.hpp>
#include <string>

#include "cases.hpp"
#include "sens_test/test_model.hpp"

// Skips the current test, with the reason, when no CUDA device or driver is usable.
#define SENS_REQUIRE_DEVICE()                                                             \
  do {                                                                                    \
    std::string why;                                                                      \
    if (!sens::backends::cuda::device_available(&why)) GTEST_SKIP() << "no GPU: " << why; \
  } while (0)

namespace sens_test {

// x' = -x in nine components: one direction more than the kernels take (SENS_MAX_WIDTH = 8).
struct NineStates : GenericModel<9> {
  static constexpr const char* name = "nine_states";
  static constexpr const char* description = "x' = -x, nine components";
  template <class T>
  static void rhs(double, const T* x, const T*, const double*, T* dxdt) {
    for (int i = 0; i < 9; ++i) dxdt[i] = -x[i];
  }
};

// An NVRTC compile of one kind of kernel: sens::backends::cuda::compile_only (the per-step
// kernels) or compile_batch_only (the batch kernel). Returns the cubin's size.
using KernelCompile = long (*)(const sens::Dynamics& dynamics, int order, int arch, std::string* log, bool verbose,
                               sens::Method method);

// Compiles the kernels of every model at order 1 and of two_body at order 2 for sm_90 (the order-2
// compiles take most of the time; SENS_TEST_NVRTC_ALL=1 compiles all of them; bench/device/run.sh
// compiles all ten on the device); for another method than the default, two_body at order 1 only
// (all with SENS_TEST_NVRTC_ALL=1). A compile error is a test failure; report(case, order, cubin
// size, ptxas log) prints what each compile gave.
template <class Report>
void compile_every_model_for_sm90(KernelCompile compile, Report report, sens::Method method = sens::Method::rk87) {
  const bool all = std::getenv("SENS_TEST_NVRTC_ALL") != nullptr;
  const bool other_method = method != sens::Method::rk87;
  for (const auto& c : all_cases()) {
    if (other_method && !all && c.name != "two_body") continue;
    for (int order : {1, 2}) {
      if (order == 2 && !all && (other_method || c.name != "two_body")) continue;
      std::string log;
      long size = 0;
      try {
        size = compile(*c.dynamics, order, 90, &log, true, method);
      } catch (const sens::Error& e) {
        ADD_FAILURE() << c.name << " order " << order << ": " << e.what();
      }
      EXPECT_GT(size, 0) << c.name;
      report(c, order, size, log);
    }
  }
}

// Fills the on-disk module cache ($SENS_CACHE_DIR) with the kernels of every model at orders 1 and
// 2 for the architecture in SENS_CUDA_PRECOMPILE (the caller skips when it is not set), so that a
// device run can start from modules compiled elsewhere (bench/device/run.sh);
// Both methods (sens::all_methods); SENS_CUDA_PRECOMPILE_ONLY=<model>:<order> restricts it to
// one kernel of the default method, <model>:<order>:<method> to one of that method (to compile in
// parallel).
inline void populate_module_cache(KernelCompile compile, const char* arch) {
  const char* only = std::getenv("SENS_CUDA_PRECOMPILE_ONLY");
  for (const auto& c : all_cases())
    for (int order : {1, 2})
      for (sens::Method method : sens::all_methods) {
        std::string key = c.name + ":" + std::to_string(order);
        if (method != sens::Method::rk87) key += std::string(":") + sens::to_string(method);
        if (only != nullptr && std::string(only) != key) continue;
        EXPECT_GT(compile(*c.dynamics, order, std::atoi(arch), nullptr, false, method), 0) << key;
      }
}

}  // namespace sens_test
