// Every backend on every model, pairwise against `variational` (directional rhs, order 2), as a
// test parameterised over backend x model. Exact methods (dual, hyperdual in both modes,
// variational with the explicit rhs) differentiate the same discrete map on the same mesh and
// agree to rounding; finite differences and complex step agree to their truncation and rounding
// error. Each case prints its measured agreement, max |a - b| / max |b| for xf, the STM, the STT
// and dxf/du.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <tuple>
#include <utility>

#include "backend_cases.hpp"

namespace {

using namespace sens_test;

struct Tolerance {
  double stm, stt, du;
};

// Asserted bounds on max |a - b| / max |b| against `variational`, about five to ten times the
// agreement measured on this machine (g++ 12, x86-64, -ffp-contract=off). The final state is
// required to be bit-identical for every backend: all of them take the state-only mesh and carry
// the state in real parts computed by the same floating-point operations.
//
// Exact backends (measured: STM <= 7.0e-15, STT <= 3.4e-14, dxf/du <= 1.2e-16, the largest on
// cr3bp; hyperdual vector is bit-identical to variational on every model).
//
// Finite differences at their default steps (eps^(1/p), eps^(1/(p+1)) relative): their error is
// the truncation error of the stencil at that step, which on the one-revolution orbit (secular
// growth of the derivatives) and on the re-entry (the exponential atmosphere over a 1500 ft step)
// is far from the eps^((p-1)/p) the default is chosen for; CD7 is the least accurate of the three
// there. The complex step is exact to rounding (measured STM <= 4.3e-15, dxf/du <= 3.6e-16).
Tolerance tolerance(const std::string& backend, const std::string& model) {
  if (backend == "variational_explicit" || backend == "dual" || backend == "hyperdual_vector" ||
      backend == "hyperdual_pairs")
    return {1e-13, 2e-13, 1e-13};
  if (backend == "complex_step") return {1e-13, 0.0, 1e-13};
  static const std::map<std::string, Tolerance> fd = {
      {"fd3/two_body", {2e-07, 2e-04, 0.0}},                    // measured 3.23e-08 3.37e-05 0.00e+00
      {"fd3/two_body_j2", {1e-08, 5e-06, 0.0}},                 // measured 1.21e-09 6.47e-07 0.00e+00
      {"fd3/cr3bp", {5e-08, 2e-05, 0.0}},                       // measured 4.88e-09 3.07e-06 0.00e+00
      {"fd3/orbit_raising", {2e-09, 5e-06, 2e-08}},             // measured 3.71e-10 6.12e-07 3.82e-09
      {"fd3/shuttle_reentry", {1e-07, 1e-04, 1e-09}},           // measured 1.02e-08 1.27e-05 1.40e-10
      {"fd5/two_body", {1e-05, 5e-03, 0.0}},                    // measured 1.92e-06 7.27e-04 0.00e+00
      {"fd5/two_body_j2", {1e-08, 2e-06, 0.0}},                 // measured 1.24e-09 2.98e-07 0.00e+00
      {"fd5/cr3bp", {2e-07, 5e-05, 0.0}},                       // measured 2.31e-08 5.40e-06 0.00e+00
      {"fd5/orbit_raising", {2e-09, 2e-06, 1e-10}},             // measured 3.27e-10 3.00e-07 1.70e-11
      {"fd5/shuttle_reentry", {5e-06, 1e-03, 2e-10}},           // measured 8.11e-07 1.52e-04 2.65e-11
      {"fd7/two_body", {2e-02, 5e-01, 0.0}},                    // measured 2.03e-03 6.11e-02 0.00e+00
      {"fd7/two_body_j2", {5e-07, 5e-05, 0.0}},                 // measured 4.77e-08 5.66e-06 0.00e+00
      {"fd7/cr3bp", {2e-05, 5e-03, 0.0}},                       // measured 3.53e-06 5.20e-04 0.00e+00
      {"fd7/orbit_raising", {1e-07, 5e-05, 2e-11}},             // measured 1.25e-08 5.56e-06 2.92e-12
      {"fd7/shuttle_reentry", {5e-03, 1e-01, 2e-09}},           // measured 8.79e-04 1.94e-02 2.02e-10
      {"fd5_adaptive/two_body", {1e-05, 5e-03, 0.0}},           // measured 1.92e-06 7.27e-04 0.00e+00
      {"fd5_adaptive/two_body_j2", {1e-08, 2e-06, 0.0}},        // measured 1.24e-09 2.98e-07 0.00e+00
      {"fd5_adaptive/cr3bp", {2e-07, 5e-05, 0.0}},              // measured 2.31e-08 5.40e-06 0.00e+00
      {"fd5_adaptive/orbit_raising", {2e-09, 2e-06, 5e-10}},    // measured 3.28e-10 3.00e-07 8.18e-11
      {"fd5_adaptive/shuttle_reentry", {5e-06, 1e-03, 2e-10}},  // measured 8.11e-07 1.52e-04 2.64e-11
  };
  return fd.at(backend + "/" + model);
}

class BackendAgreement : public ::testing::TestWithParam<std::tuple<BackendCase, std::string>> {};

TEST_P(BackendAgreement, MatchesVariational) {
  const BackendCase& bc = std::get<0>(GetParam());
  const std::string& model = std::get<1>(GetParam());
  const ModelCase mc = model_case(model);
  const sens::Result& ref = reference(model);
  const sens::Result r = run(mc, bc.backend, bc.options, bc.order);
  const Tolerance tol = tolerance(bc.label, model);

  const int n = mc.dynamics->state_dim(), m = mc.dynamics->control_dim();
  ASSERT_EQ(r.xf.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(r.stm.size(), static_cast<std::size_t>(n * n));
  ASSERT_EQ(r.dxf_du.size(), static_cast<std::size_t>(n * m));
  const double exf = max_rel_diff(r.xf, ref.xf), estm = max_rel_diff(r.stm, ref.stm),
               edu = max_rel_diff(r.dxf_du, ref.dxf_du);
  const double estt = bc.order == 2 ? max_rel_diff(r.stt, ref.stt) : 0.0;
  std::printf("[agreement] %-20s %-16s xf %.2e  stm %.2e  stt %.2e  dxf_du %.2e\n", bc.label.c_str(), model.c_str(),
              exf, estm, estt, edu);
  EXPECT_EQ(r.xf, ref.xf) << "the state should be bit-identical to variational's";
  EXPECT_TRUE(near_rel("stm", r.stm, ref.stm, tol.stm));
  if (m > 0) {
    EXPECT_TRUE(near_rel("dxf_du", r.dxf_du, ref.dxf_du, tol.du));
  }
  if (bc.order == 2) {
    ASSERT_EQ(r.stt.size(), static_cast<std::size_t>(n * n * n));
    EXPECT_TRUE(near_rel("stt", r.stt, ref.stt, tol.stt));
    // The STT is symmetric in its last two indices, exactly.
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < j; ++k)
          ASSERT_EQ(r.stt[(i * n + j) * n + k], r.stt[(i * n + k) * n + j])
              << "Psi[" << i << "][" << j << "][" << k << "]";
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackendsAllModels, BackendAgreement,
                         ::testing::Combine(::testing::ValuesIn(backend_cases()), ::testing::ValuesIn(model_names())),
                         [](const auto& tp) { return std::get<0>(tp.param).label + "_" + std::get<1>(tp.param); });

// Every exact backend, at every order it supports, takes the mesh of the state-only run: the step
// control sees real parts only, so Problem::record_mesh gives identical mesh_t and mesh_h.
class ExactMesh : public ::testing::TestWithParam<std::string> {};

TEST_P(ExactMesh, AllExactBackendsTakeTheStateOnlyMesh) {
  const ModelCase mc = model_case(GetParam());
  const sens::Result base = run(mc, "variational", {}, 0, true);
  ASSERT_FALSE(base.mesh_t.empty());
  ASSERT_EQ(base.mesh_t.size(), base.mesh_h.size());
  struct Run {
    std::string label, backend;
    Options options;
    int order;
  };
  const std::vector<Run> runs = {{"variational o1", "variational", {}, 1},
                                 {"variational o2", "variational", {}, 2},
                                 {"variational explicit o2", "variational", {{"rhs", "explicit"}}, 2},
                                 {"dual", "dual", {}, 1},
                                 {"hyperdual vector o1", "hyperdual", {}, 1},
                                 {"hyperdual vector o2", "hyperdual", {}, 2},
                                 {"hyperdual pairs o2", "hyperdual", {{"mode", "pairs"}}, 2}};
  for (const Run& rr : runs) {
    const sens::Result r = run(mc, rr.backend, rr.options, rr.order, true);
    EXPECT_EQ(r.mesh_t, base.mesh_t) << rr.label;
    EXPECT_EQ(r.mesh_h, base.mesh_h) << rr.label;
    EXPECT_EQ(r.xf, base.xf) << rr.label << ": the state part should be the state-only computation, bit for bit";
  }
}

// The approximate backends run their nominal (and, with mesh=frozen, their perturbed) propagations
// on the same mesh; when they record it, it is the state-only one.
TEST_P(ExactMesh, ApproximateBackendsReportTheStateOnlyMesh) {
  const ModelCase mc = model_case(GetParam());
  const sens::Result base = run(mc, "variational", {}, 0, true);
  for (const auto& [label, backend] : {std::pair<std::string, std::string>{"finite-difference", "finite-difference"},
                                       {"complex-step", "complex-step"}}) {
    const sens::Result r = run(mc, backend, {}, 1, true);
    std::printf("[mesh] %-16s %-18s records %zu steps (state-only run: %zu)\n", GetParam().c_str(), label.c_str(),
                r.mesh_t.size(), base.mesh_t.size());
    EXPECT_EQ(r.mesh_t, base.mesh_t) << label;
    EXPECT_EQ(r.mesh_h, base.mesh_h) << label;
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, ExactMesh, ::testing::ValuesIn(model_names()),
                         [](const auto& tp) { return tp.param; });

}  // namespace
