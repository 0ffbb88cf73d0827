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
// Finite differences at their default steps (step=auto: searched per input from eps^(1/(p+1))
// down, the estimate that agrees best with its neighbours). With the old fixed default
// eps^(1/(p+1)) max(|z_j|, 1) the one-revolution orbit (secular growth of the derivatives) and the
// re-entry (the exponential atmosphere over a 1500 ft step) were far off (fd7/two_body: STM 2e-3,
// STT 6e-2); these bounds are ten times tighter than that for every case. The complex step is exact
// to rounding (measured STM <= 4.3e-15, dxf/du <= 3.6e-16).
Tolerance tolerance(const std::string& backend, const std::string& model) {
  if (backend == "variational_explicit" || backend == "dual" || backend == "hyperdual_vector" ||
      backend == "hyperdual_pairs")
    return {1e-13, 2e-13, 1e-13};
  if (backend == "complex_step") return {1e-13, 0.0, 1e-13};
  static const std::map<std::string, Tolerance> fd = {
      {"fd3/two_body", {2e-8, 1e-5, 0.0}},                    // measured 1.31e-09 8.66e-07 0.00e+00
      {"fd3/two_body_j2", {1e-8, 2e-5, 0.0}},                 // measured 6.81e-10 1.32e-06 0.00e+00
      {"fd3/cr3bp", {1e-8, 1e-5, 0.0}},                       // measured 1.13e-09 7.76e-07 0.00e+00
      {"fd3/orbit_raising", {5e-9, 2e-5, 2e-7}},              // measured 2.99e-10 1.46e-06 1.63e-08
      {"fd3/shuttle_reentry", {5e-10, 5e-7, 2e-9}},           // measured 3.88e-11 2.77e-08 1.44e-10
      {"fd5/two_body", {1e-9, 5e-8, 0.0}},                    // measured 1.02e-10 4.30e-09 0.00e+00
      {"fd5/two_body_j2", {1e-10, 5e-8, 0.0}},                // measured 9.72e-12 3.66e-09 0.00e+00
      {"fd5/cr3bp", {2e-10, 1e-7, 0.0}},                      // measured 1.69e-11 8.89e-09 0.00e+00
      {"fd5/orbit_raising", {5e-11, 5e-8, 2e-10}},            // measured 3.48e-12 2.73e-09 1.71e-11
      {"fd5/shuttle_reentry", {5e-11, 2e-8, 1e-10}},          // measured 2.81e-12 1.35e-09 8.60e-12
      {"fd7/two_body", {1e-10, 5e-8, 0.0}},                   // measured 6.76e-12 3.98e-09 0.00e+00
      {"fd7/two_body_j2", {1e-10, 1e-8, 0.0}},                // measured 6.55e-12 8.50e-10 0.00e+00
      {"fd7/cr3bp", {5e-11, 5e-9, 0.0}},                      // measured 2.73e-12 3.92e-10 0.00e+00
      {"fd7/orbit_raising", {2e-11, 1e-8, 5e-11}},            // measured 1.61e-12 1.13e-09 2.92e-12
      {"fd7/shuttle_reentry", {1e-12, 1e-9, 5e-12}},          // measured 1.23e-13 1.23e-10 5.62e-13
      {"fd5_adaptive/two_body", {5e-10, 1e-7, 0.0}},          // measured 3.58e-11 6.68e-09 0.00e+00
      {"fd5_adaptive/two_body_j2", {2e-10, 5e-8, 0.0}},       // measured 2.34e-11 4.06e-09 0.00e+00
      {"fd5_adaptive/cr3bp", {1e-10, 1e-7, 0.0}},             // measured 8.57e-12 8.80e-09 0.00e+00
      {"fd5_adaptive/orbit_raising", {2e-11, 5e-7, 1e-9}},    // measured 1.32e-12 3.01e-08 8.19e-11
      {"fd5_adaptive/shuttle_reentry", {1e-9, 2e-7, 1e-10}},  // measured 6.33e-11 2.04e-08 7.26e-12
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
