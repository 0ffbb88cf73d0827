// Every CPU backend honours IntegratorOptions::method: with Verner's 9(8) pair the exact backends
// (variational with either rhs, dual, hyperdual in both modes) take the Verner state-only mesh,
// carry its state bit for bit and agree with each other to rounding, as they do with RK8(7)13M;
// finite differences and the complex step integrate on the same Verner mesh; and the mesh is not
// RK8(7)13M's.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "backend_cases.hpp"

namespace {

using namespace sens_test;

sens::Problem problem_of(const ModelCase& mc, int order, sens::Method method) {
  sens::Problem pb;
  pb.x0 = mc.x0;
  pb.u = mc.u;
  pb.t0 = 0.0;
  pb.tf = mc.tf;
  pb.order = order;
  pb.integrator.rtol = pb.integrator.atol = mc.tol;
  pb.integrator.method = method;
  pb.record_mesh = true;
  return pb;
}

class MethodVerner98 : public ::testing::TestWithParam<std::string> {};

TEST_P(MethodVerner98, ExactBackendsTakeTheVernerMeshAndAgreeToRounding) {
  const ModelCase mc = model_case(GetParam());
  const sens::Result base = run_problem(mc, "variational", {}, problem_of(mc, 0, sens::Method::verner98));
  const sens::Result rk87 = run_problem(mc, "variational", {}, problem_of(mc, 0, sens::Method::rk87));
  ASSERT_TRUE(base.ok()) << base.message;
  ASSERT_FALSE(base.mesh_t.empty());
  EXPECT_NE(base.mesh_t, rk87.mesh_t) << "the method must change the mesh";
  const sens::Result ref = run_problem(mc, "variational", {}, problem_of(mc, 2, sens::Method::verner98));
  struct Run {
    std::string label, backend;
    Options options;
    int order;
  };
  const std::vector<Run> runs = {{"variational o1", "variational", {}, 1},
                                 {"variational explicit o2", "variational", {{"rhs", "explicit"}}, 2},
                                 {"dual", "dual", {}, 1},
                                 {"hyperdual vector o2", "hyperdual", {}, 2},
                                 {"hyperdual pairs o2", "hyperdual", {{"mode", "pairs"}}, 2}};
  for (const Run& rr : runs) {
    const sens::Result r = run_problem(mc, rr.backend, rr.options, problem_of(mc, rr.order, sens::Method::verner98));
    ASSERT_TRUE(r.ok()) << rr.label << ": " << r.message;
    EXPECT_EQ(r.mesh_t, base.mesh_t) << rr.label;
    EXPECT_EQ(r.mesh_h, base.mesh_h) << rr.label;
    EXPECT_EQ(r.xf, base.xf) << rr.label << ": the state should be the state-only computation, bit for bit";
    const double estm = max_rel_diff(r.stm, ref.stm), estt = rr.order == 2 ? max_rel_diff(r.stt, ref.stt) : 0.0;
    std::printf("[verner98] %-16s %-24s stm %.2e  stt %.2e vs variational\n", GetParam().c_str(), rr.label.c_str(),
                estm, estt);
    // The bounds of BackendAgreement for the exact backends (RK8(7)13M).
    EXPECT_TRUE(near_rel("stm", r.stm, ref.stm, 1e-13)) << rr.label;
    if (rr.order == 2) {
      EXPECT_TRUE(near_rel("stt", r.stt, ref.stt, 2e-13)) << rr.label;
    }
    if (!r.dxf_du.empty()) {
      EXPECT_TRUE(near_rel("dxf_du", r.dxf_du, ref.dxf_du, 1e-13)) << rr.label;
    }
  }
  // The approximate backends integrate on the Verner mesh too (their nominal run reports it).
  for (const std::string backend : {"finite-difference", "complex-step"}) {
    const sens::Result r = run_problem(mc, backend, {}, problem_of(mc, 1, sens::Method::verner98));
    ASSERT_TRUE(r.ok()) << backend << ": " << r.message;
    EXPECT_EQ(r.mesh_t, base.mesh_t) << backend;
    EXPECT_EQ(r.xf, base.xf) << backend;
    std::printf("[verner98] %-16s %-24s stm %.2e vs variational\n", GetParam().c_str(), backend.c_str(),
                max_rel_diff(r.stm, ref.stm));
    EXPECT_TRUE(near_rel("stm", r.stm, ref.stm, 1e-7)) << backend;
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, MethodVerner98, ::testing::ValuesIn(model_names()),
                         [](const auto& tp) { return tp.param; });

// Output times (Problem::times) are one extra step of the run's method from an accepted point:
// with Verner 9(8) they agree with separate propagations to those times as RK8(7)13M's do.
TEST(MethodVerner98Outputs, OutputTimesAreStepsOfTheRunsMethod) {
  const ModelCase mc = model_case("two_body");
  sens::Problem pb = problem_of(mc, 1, sens::Method::verner98);
  pb.record_mesh = false;
  pb.times = {0.3 * mc.tf, 0.71 * mc.tf};
  const sens::Result r = run_problem(mc, "dual", {}, pb);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.outputs.size(), 2u);
  for (std::size_t k = 0; k < pb.times.size(); ++k) {
    sens::Problem one = problem_of(mc, 1, sens::Method::verner98);
    one.record_mesh = false;
    one.tf = pb.times[k];
    const sens::Result s = run_problem(mc, "dual", {}, one);
    EXPECT_TRUE(near_rel("x(t_k)", r.outputs[k].xf, s.xf, 1e-13)) << k;
    EXPECT_TRUE(near_rel("stm(t_k)", r.outputs[k].stm, s.stm, 1e-11)) << k;
  }
}

}  // namespace
