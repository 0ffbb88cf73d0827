// Outputs along the way (Problem::times, Result::outputs): the state and its
// derivatives at requested times, from the same run and without changing its mesh. Each output is
// one extra RK8(7)13M step from the accepted point before it, so it equals a separate propagation
// to that time within the local error of one step; the STMs along the way obey the group property.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "backend_cases.hpp"
#include "sens_test/compare.hpp"
#include "sens_test/reference_orbit.hpp"

namespace {

using namespace sens_test;
using Mat6 = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;

sens::Problem seed_problem(double revolutions, int order) {
  sens::Problem p;
  p.x0 = seed_state();
  p.tf = revolutions * seed_period();
  p.order = order;
  return p;
}

TEST(OutputTimes, EqualSeparatePropagationsToEachTimeAndLeaveTheMeshAlone) {
  const ModelCase mc = model_case("two_body");
  sens::Problem p = seed_problem(3.0, 2);
  const double T = seed_period();
  p.times = {0.0, 0.3 * T, 1.7 * T, 2.5 * T, 3.0 * T};
  p.record_mesh = true;
  const sens::Result r = run_problem(mc, "hyperdual", {}, p);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.outputs.size(), p.times.size());
  // The mesh is the one of the run without outputs.
  sens::Problem plain = p;
  plain.times.clear();
  const sens::Result rp = run_problem(mc, "hyperdual", {}, plain);
  EXPECT_EQ(r.mesh_t, rp.mesh_t);
  EXPECT_EQ(r.xf, rp.xf);
  EXPECT_EQ(r.stm, rp.stm);
  // t0: the initial state and identities.
  EXPECT_EQ(r.outputs[0].t, 0.0);
  EXPECT_EQ(r.outputs[0].xf, p.x0);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_EQ(r.outputs[0].stm[i * 6 + j], i == j ? 1.0 : 0.0);
  // tf: the final result itself.
  EXPECT_EQ(r.outputs.back().xf, r.xf);
  EXPECT_EQ(r.outputs.back().stt, r.stt);
  for (std::size_t k = 1; k + 1 < p.times.size(); ++k) {
    SCOPED_TRACE("t = " + std::to_string(p.times[k] / T) + " revolutions");
    sens::Problem to_k = plain;
    to_k.tf = p.times[k];
    const sens::Result direct = run_problem(mc, "hyperdual", {}, to_k);
    const sens::Output& o = r.outputs[k];
    EXPECT_EQ(o.t, p.times[k]);
    // Documented agreement (docs: the local error of one step at rtol = atol = 1e-14, amplified by
    // the derivatives' growth along the orbit): measured 1e-15 (xf), 1e-13 (STM), 1e-12 (STT).
    EXPECT_TRUE(near_rel("xf", o.xf, direct.xf, 1e-13));
    EXPECT_TRUE(near_rel("stm", o.stm, direct.stm, 1e-11));
    EXPECT_TRUE(near_rel("stt", o.stt, direct.stt, 1e-10));
  }
}

TEST(OutputTimes, TheStmsAlongTheWayObeyTheGroupProperty) {
  // Phi(t2, t0) = Phi(t2, t1) Phi(t1, t0), with Phi(t2, t1) a separate propagation from x(t1).
  const ModelCase mc = model_case("two_body");
  const double T = seed_period();
  sens::Problem p = seed_problem(2.0, 1);
  p.times = {0.7 * T};
  const sens::Result r = run_problem(mc, "dual", {}, p);
  ASSERT_EQ(r.outputs.size(), 1u);
  sens::Problem second = p;
  second.times.clear();
  second.t0 = p.times[0];
  second.x0 = r.outputs[0].xf;
  const sens::Result r21 = run_problem(mc, "dual", {}, second);
  const Mat6 phi10 = Mat6(r.outputs[0].stm.data()), phi21 = Mat6(r21.stm.data());
  const Mat6 product = phi21 * phi10;
  const std::vector<double> prod(product.data(), product.data() + 36);
  EXPECT_TRUE(near_rel("Phi(t2,t1) Phi(t1,t0) vs Phi(t2,t0)", prod, r.stm, 1e-9));
  EXPECT_TRUE(near_rel("x(t2)", r21.xf, r.xf, 1e-12));
}

TEST(OutputTimes, EveryBackendThatGivesThemAgrees) {
  const ModelCase mc = model_case("orbit_raising");  // with a control: dxf_du along the way too
  sens::Problem p;
  p.x0 = mc.x0;
  p.u = mc.u;
  p.tf = mc.tf;
  p.order = 2;
  p.times = {0.5, 1.25, 2.0};
  p.wrt = {"thrust"};
  const sens::Result ref = run_problem(mc, "hyperdual", {}, p);
  struct Other {
    const char* backend;
    Options options;
    double tol;
  };
  for (const Other& o : {Other{"variational", {{"rhs", "directional"}}, 0.0}, Other{"variational", {}, 1e-12},
                         Other{"hyperdual", {{"mode", "pairs"}}, 1e-12}, Other{"finite-difference", {}, 1e-5}}) {
    SCOPED_TRACE(o.backend);
    const sens::Result r = run_problem(mc, o.backend, o.options, p);
    ASSERT_EQ(r.outputs.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(r.outputs[k].xf, ref.outputs[k].xf);
      EXPECT_TRUE(near_rel("stm", r.outputs[k].stm, ref.outputs[k].stm, o.tol));
      EXPECT_TRUE(near_rel("dxf_du", r.outputs[k].dxf_du, ref.outputs[k].dxf_du, o.tol));
      EXPECT_TRUE(near_rel("dxf_dp", r.outputs[k].dxf_dp, ref.outputs[k].dxf_dp, o.tol));
      EXPECT_TRUE(
          near_rel("d2xf_dz2", r.outputs[k].d2xf_dz2, ref.outputs[k].d2xf_dz2, o.tol == 0.0 ? 0.0 : 100 * o.tol));
    }
  }
  p.order = 1;
  const sens::Result first = run_problem(mc, "dual", {}, p);
  for (const char* b : {"complex-step"}) {
    const sens::Result r = run_problem(mc, b, {}, p);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_TRUE(near_rel("stm", r.outputs[k].stm, first.outputs[k].stm, 1e-12));
  }
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(first.outputs[k].stm, ref.outputs[k].stm);
}

TEST(OutputTimes, BadTimesAreRefusedNamingThem) {
  const ModelCase mc = model_case("two_body");
  sens::Problem p = seed_problem(1.0, 1);
  for (const auto& [times, message] : std::vector<std::pair<std::vector<double>, std::string>>{
           {{-1.0}, "output time 0 (-1) must lie between t0 = 0 and tf = "},
           {{10.0, 5.0}, "output times must run from t0 towards tf without repeating, but time 1 (5) follows 10"},
           {{10.0, 10.0}, "output times must run from t0 towards tf without repeating, but time 1 (10) follows 10"}}) {
    p.times = times;
    try {
      (void)run_problem(mc, "dual", {}, p);
      ADD_FAILURE() << message;
    } catch (const sens::Error& e) {
      EXPECT_EQ(e.kind(), sens::ErrorKind::invalid_input);
      EXPECT_EQ(std::string(e.what()).rfind(message, 0), 0u) << e.what();
    }
  }
}

}  // namespace
