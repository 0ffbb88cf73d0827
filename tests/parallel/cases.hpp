// Shared fixtures of the parallel / cuda tests: one propagation problem per model, the models built
// from their single header with that header's text as device source (as the model plugins do), and
// the comparison of two results.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sens/backends/dual.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/engine.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/cr3bp.hpp>
#include <sens/models/orbit_raising.hpp>
#include <sens/models/shuttle_reentry.hpp>
#include <sens/models/two_body.hpp>
#include <sens/models/two_body_j2.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sens_test/compare.hpp"
#include "sens_test/owned_backend.hpp"
#include "sens_test/reference_orbit.hpp"

namespace sens_test {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The model header's text lives as long as the process (Dynamics keeps a string_view).
inline const std::string& model_source(const std::string& header) {
  static std::vector<std::unique_ptr<std::string>> keep;
  keep.push_back(std::make_unique<std::string>(
      read_text(std::string(SENS_TEST_SOURCE_DIR) + "/models/include/sens/models/" + header)));
  return *keep.back();
}

struct Case {
  std::string name;
  std::shared_ptr<sens::Dynamics> dynamics;
  std::vector<double> x0, u;
  double tof = 0.0;
};

template <class M>
std::shared_ptr<sens::Dynamics> make_model(const std::string& header, const char* type) {
  return std::make_shared<sens::ModelDynamics<M>>(model_source(header), type);
}

inline std::vector<Case> all_cases() {
  using namespace sens::models;
  std::vector<Case> c;
  // The reference orbit (sens_test/reference_orbit.hpp), three and two periods.
  c.push_back(
      {"two_body", make_model<TwoBody>("two_body.hpp", "sens::models::TwoBody"), seed_state(), {}, 3 * seed_period()});
  c.push_back({"two_body_j2",
               make_model<TwoBodyJ2>("two_body_j2.hpp", "sens::models::TwoBodyJ2"),
               seed_state(),
               {},
               2 * seed_period()});
  // An Earth-Moon L1 Lyapunov-like start, one nondimensional period.
  c.push_back(
      {"cr3bp", make_model<Cr3bp>("cr3bp.hpp", "sens::models::Cr3bp"), {0.8234, 0.0, 0.0, 0.0, 0.1263, 0.0}, {}, 2.7});
  c.push_back({"orbit_raising",
               make_model<OrbitRaising>("orbit_raising.hpp", "sens::models::OrbitRaising"),
               {1.0, 0.0, 0.0, 1.0},
               {0.3},
               3.32});
  constexpr double deg = 3.14159265358979323846 / 180.0;
  c.push_back({"shuttle_reentry",
               make_model<ShuttleReentry>("shuttle_reentry.hpp", "sens::models::ShuttleReentry"),
               {260000.0, 0.0, 0.0, 25600.0, -1.0 * deg, 90.0 * deg},
               {17.0 * deg, -40.0 * deg},
               300.0});
  return c;
}

inline sens::Problem problem_for(const Case& c, int order, double tol = 1e-13) {
  sens::Problem p;
  p.x0 = c.x0;
  p.u = c.u;
  p.t0 = 0.0;
  p.tf = c.tof;
  p.order = order;
  p.integrator.rtol = tol;
  p.integrator.atol = tol;
  return p;
}

// The exact forward-mode backend of an order, the reference of the per-step algorithm: dual (order
// 1), hyper-dual (order 2).
inline const sens::SensitivityBackend& forward_mode_backend(int order) {
  static const sens_test::OwnedBackend dual{sens::backends::dual::create()};
  static const sens_test::OwnedBackend hyperdual{sens::backends::hyperdual::create()};
  if (order == 1) return dual;
  return hyperdual;
}

// `a` is `ref` to within `tol` (max |a - b| / max |b|, sens_test/compare.hpp), with the same number
// of steps and the state to 1e-15; the STT where `ref` has order 2, dxf/du where `ref` has it.
inline void expect_same(const sens::Result& a, const sens::Result& ref, double tol, const std::string& what) {
  EXPECT_EQ(a.steps, ref.steps) << what;
  EXPECT_TRUE(near_rel("xf", a.xf, ref.xf, 1e-15)) << what;
  EXPECT_TRUE(near_rel("stm", a.stm, ref.stm, tol)) << what;
  if (ref.order == 2) {
    EXPECT_TRUE(near_rel("stt", a.stt, ref.stt, tol)) << what;
  }
  if (!ref.dxf_du.empty()) {
    EXPECT_TRUE(near_rel("dxf_du", a.dxf_du, ref.dxf_du, tol)) << what;
  }
}

}  // namespace sens_test
