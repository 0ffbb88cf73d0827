// The cases of the backend tests: every model with a representative problem, every backend
// configuration, and the helpers that run them (compared with sens_test/compare.hpp).
#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <ostream>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <string>
#include <vector>

#include "sens_test/compare.hpp"
#include "sens_test/reference_orbit.hpp"

namespace sens_test {

using Vec = std::vector<double>;
using Options = std::map<std::string, std::string>;
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

// ---- models and their problems ------------------------------------------------------------------

struct ModelCase {
  std::string label;
  const sens::Dynamics* dynamics;
  Vec x0, u;
  double tf;
  double tol;  // rtol = atol
};

// The in-tree model `name`, compiled once in its plugin (sens_in_tree); an unknown name throws.
inline const sens::Dynamics& dynamics_of(const std::string& name) { return sens_in_tree::model(name); }

inline ModelCase model_case(const std::string& name) {
  // The reference orbit (sens_test/reference_orbit.hpp), one period.
  if (name == "two_body") return {name, &dynamics_of(name), seed_state(), {}, seed_period(), 1e-14};
  if (name == "two_body_j2") {
    // A 7000 km, 51.6 deg inclined, slightly eccentric LEO orbit, about one period.
    const double r = 7000.0, v = 1.01 * std::sqrt(kMu / r), inc = 51.6 * deg;
    return {name, &dynamics_of(name), {r, 0.0, 0.0, 0.0, v * std::cos(inc), v * std::sin(inc)}, {}, 6000.0, 1e-14};
  }
  if (name == "cr3bp") return {name, &dynamics_of(name), {0.45, -0.6, 0.2, 0.3, -0.15, 0.05}, {}, 3.0, 1e-14};
  if (name == "orbit_raising") return {name, &dynamics_of(name), {1.0, 0.0, 0.0, 1.0}, {0.3}, 3.0, 1e-14};
  // Betts' entry interface (h = 260000 ft, v = 25600 ft/s, gamma = -1 deg, psi = 90 deg), 200 s of
  // flight at alpha = 17 deg, bank = -75 deg.
  if (name == "shuttle_reentry")
    return {name,
            &dynamics_of(name),
            {260000.0, 0.0, 0.0, 25600.0, -1.0 * deg, 90.0 * deg},
            {17.0 * deg, -75.0 * deg},
            200.0,
            1e-13};
  throw sens::Error(sens::ErrorKind::not_found, "backend_cases.hpp: no problem for model '" + name + "'");
}

inline const std::vector<std::string>& model_names() { return sens_in_tree::model_names(); }

// ---- backends -----------------------------------------------------------------------------------

// The in-tree backend `name` (sens_in_tree); an unknown name throws.
inline const sens::SensitivityBackend& backend_of(const std::string& name) { return sens_in_tree::backend(name); }

// One backend configuration: the backend, its options, and the highest order it is run at.
struct BackendCase {
  std::string label;
  std::string backend;
  Options options;
  int order;
};

// The label, not the struct's bytes, in gtest's messages.
inline void PrintTo(const BackendCase& bc, std::ostream* os) { *os << bc.label; }

inline const std::vector<BackendCase>& backend_cases() {
  static const std::vector<BackendCase> cases = {
      {"variational_explicit", "variational", {{"rhs", "explicit"}}, 2},
      {"dual", "dual", {}, 1},
      {"hyperdual_vector", "hyperdual", {{"mode", "vector"}}, 2},
      {"hyperdual_pairs", "hyperdual", {{"mode", "pairs"}}, 2},
      {"fd3", "finite-difference", {{"stencil", "3"}}, 2},
      {"fd5", "finite-difference", {{"stencil", "5"}}, 2},
      {"fd7", "finite-difference", {{"stencil", "7"}}, 2},
      {"fd5_adaptive", "finite-difference", {{"stencil", "5"}, {"mesh", "adaptive"}}, 2},
      {"complex_step", "complex-step", {}, 1},
  };
  return cases;
}

inline sens::Result run(const ModelCase& mc, const std::string& backend, const Options& options, int order,
                        bool record_mesh = false, double tf = 0.0) {
  sens::Problem pb;
  pb.x0 = mc.x0;
  pb.u = mc.u;
  pb.t0 = 0.0;
  pb.tf = tf != 0.0 ? tf : mc.tf;
  pb.order = order;
  pb.integrator.rtol = pb.integrator.atol = mc.tol;
  pb.options = options;
  pb.record_mesh = record_mesh;
  return sens::propagate(*mc.dynamics, backend_of(backend), pb);
}

// A problem of the caller's, run with one backend configuration (options replaced).
inline sens::Result run_problem(const ModelCase& mc, const std::string& backend, const Options& options,
                                sens::Problem pb) {
  pb.options = options;
  return sens::propagate(*mc.dynamics, backend_of(backend), pb);
}

// Plain-double state propagation with the adaptive RK8(7)13M driver, controls u held constant.
inline Vec integrate_double(const sens::Dynamics& d, Vec x, const Vec& u, double tf, double tol) {
  const Vec p = sens::default_parameters(d);
  auto f = [&](double t, const double* y, double* dy) { d.rhs(t, y, u.empty() ? nullptr : u.data(), p.data(), dy); };
  sens::IntegratorOptions opt;
  opt.rtol = opt.atol = tol;
  sens::IntegratorWorkspace<double> ws;
  ws.resize(d.state_dim());
  const sens::IntegrationStats st =
      sens::integrate_adaptive(f, d.state_dim(), d.state_dim(), 0.0, tf, x.data(), opt, ws);
  if (st.status != sens::IntegrationStatus::success) x.assign(x.size(), std::nan(""));
  return x;
}

// The `variational` reference of a model (directional rhs, order 2), computed once per process.
inline const sens::Result& reference(const std::string& model) {
  static std::map<std::string, sens::Result> cache;
  auto it = cache.find(model);
  if (it == cache.end()) it = cache.emplace(model, run(model_case(model), "variational", {}, 2)).first;
  return it->second;
}

}  // namespace sens_test
