// The per-CPU copies of the hot functions (SENS_HOST_CLONES, config.hpp) compute the same bits as
// a build without them. The baseline is compiled in this build tree too: the two_body and
// shuttle_reentry models and the dual, hyperdual and variational backends without
// SENS_CPU_DISPATCH (tests/backends/CMakeLists.txt, baseline x86-64 code only), loaded as plugins
// of their own folder beside the in-tree ones. This process runs the in-tree copies for the CPU it
// is on (AVX-512F, AVX2 or the baseline) and compares every result bit for bit.
#include <gtest/gtest.h>

#include <cstdio>
#include <sens/plugin/registry.hpp>
#include <string>
#include <vector>

#include "backend_cases.hpp"

namespace {

using namespace sens_test;

const char* cpu_copy() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx512f")) return "avx512f";
  if (__builtin_cpu_supports("avx2")) return "avx2";
#endif
  return "default";
}

TEST(CpuDispatch, PropagationsAreTheBitsOfTheBaselineBuild) {
#if !defined(SENS_TEST_BASELINE_PLUGIN_DIR)
  GTEST_SKIP() << "SENS_CPU_DISPATCH is off in this build: there are no per-CPU copies to compare";
#else
  std::printf("[cpu dispatch] this CPU runs the %s copies\n", cpu_copy());
  const sens::Registry baseline({SENS_TEST_BASELINE_PLUGIN_DIR});
  struct Run {
    const char* backend;
    Options options;
    int order;
  };
  const std::vector<Run> runs = {{"dual", {}, 1},
                                 {"hyperdual", {}, 2},
                                 {"variational", {{"rhs", "directional"}}, 2},
                                 {"variational", {{"rhs", "explicit"}}, 2}};
  for (const char* model : {"two_body", "shuttle_reentry"}) {
    const ModelCase mc = model_case(model);
    const auto base_model = baseline.load_model(model);
    for (const Run& run : runs) {
      const auto base_backend = baseline.load_backend(run.backend);
      sens::Problem pb;
      pb.x0 = mc.x0;
      pb.u = mc.u;
      pb.tf = mc.tf;
      pb.order = run.order;
      pb.integrator.rtol = pb.integrator.atol = mc.tol;
      pb.options = run.options;
      const sens::Result got = sens::propagate(*mc.dynamics, backend_of(run.backend), pb);
      const sens::Result ref = sens::propagate(*base_model, *base_backend, pb);
      std::string what = std::string(model) + " " + run.backend;
      for (const auto& [key, value] : run.options) what += " " + key + "=" + value;
      what += " order " + std::to_string(run.order) + " on the " + cpu_copy() + " copies";
      ASSERT_TRUE(got.ok() && ref.ok()) << what << ": " << got.message << " / " << ref.message;
      EXPECT_GT(got.steps, 10) << what;
      EXPECT_EQ(got.steps, ref.steps) << what;
      EXPECT_EQ(got.rejected_steps, ref.rejected_steps) << what;
      EXPECT_EQ(got.xf, ref.xf) << what;
      EXPECT_EQ(got.stm, ref.stm) << what;
      EXPECT_EQ(got.stt, ref.stt) << what;
      EXPECT_EQ(got.dxf_du, ref.dxf_du) << what;
      EXPECT_EQ(got.stm.size(), mc.x0.size() * mc.x0.size()) << what;
    }
  }
#endif
}

}  // namespace
