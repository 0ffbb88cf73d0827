// Shared fixtures of the parallel / cuda tests: one propagation problem per model (the in-tree
// plugins, which carry their header's text as device source), and the comparison of two results.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <sens/backends/dual.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/engine.hpp>
#include <sens_in_tree/in_tree.hpp>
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

struct Case {
  std::string name;
  std::shared_ptr<const sens::Dynamics> dynamics;
  std::vector<double> x0, u;
  double tof = 0.0;
};

// The in-tree model `name` (sens_in_tree: its plugin, with the header's text for NVRTC).
inline std::shared_ptr<const sens::Dynamics> make_model(const std::string& name) {
  return sens_in_tree::model_ptr(name);
}

inline std::vector<Case> all_cases() {
  std::vector<Case> c;
  // The reference orbit (sens_test/reference_orbit.hpp), three and two periods.
  c.push_back({"two_body", make_model("two_body"), seed_state(), {}, 3 * seed_period()});
  c.push_back({"two_body_j2", make_model("two_body_j2"), seed_state(), {}, 2 * seed_period()});
  // An Earth-Moon L1 Lyapunov-like start, one nondimensional period.
  c.push_back({"cr3bp", make_model("cr3bp"), {0.8234, 0.0, 0.0, 0.0, 0.1263, 0.0}, {}, 2.7});
  c.push_back({"orbit_raising", make_model("orbit_raising"), {1.0, 0.0, 0.0, 1.0}, {0.3}, 3.32});
  constexpr double deg = 3.14159265358979323846 / 180.0;
  c.push_back({"shuttle_reentry",
               make_model("shuttle_reentry"),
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
