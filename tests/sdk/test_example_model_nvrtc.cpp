// The example model examples/drag_model/drag.hpp with the `cuda` backend: NVRTC compiles its
// kernels from the header's text (no device needed). The SDK test runs `sens validate --backends
// all` on the installed plugin, where `cuda` is unavailable without a GPU; this shows that the
// model as written (optional members left out, its own namespace) is one that `cuda` can run.
#include <gtest/gtest.h>

#include <sens/backends/cuda.hpp>
#include <sens/model_adapter.hpp>
#include <string>

#include "drag.hpp"

extern const char sens_sdk_drag_source[];

namespace {

TEST(ExampleModel, CudaCompilesTheDragModelsKernelsWithoutADevice) {
  const sens::ModelDynamics<example::Drag> model(sens_sdk_drag_source, "example::Drag");
  std::string log;
  EXPECT_GT(sens::backends::cuda::compile_only(model, 1, 90, &log), 0) << log;
}

}  // namespace
