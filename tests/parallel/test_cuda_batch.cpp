// The GPU batch of the `cuda` backend (issue 12, item 3): one trajectory per GPU thread.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <sens/backends/cuda.hpp>
#include <string>

#include "cases.hpp"

namespace {

using namespace sens_test;

// NVRTC compiles the batch kernel of every model at orders 1 and 2 for sm_90, without a device,
// and prints ptxas's resource usage (registers, stack frame, spills).
TEST(CudaBatchNvrtc, CompilesTheBatchKernelOfEveryModelForSm90WithoutADevice) {
  for (const auto& c : all_cases()) {
    for (int order : {1, 2}) {
      std::string log;
      long size = 0;
      try {
        size = sens::backends::cuda::compile_batch_only(*c.dynamics, order, 90, &log, true);
      } catch (const sens::Error& e) {
        ADD_FAILURE() << c.name << " order " << order << ": " << e.what();
      }
      EXPECT_GT(size, 0) << c.name;
      std::cout << "[ nvrtc batch ] " << c.name << " order " << order << ": cubin " << size << " bytes; ptxas: " << log
                << "\n";
    }
  }
}

}  // namespace
