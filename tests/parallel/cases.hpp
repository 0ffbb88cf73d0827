// Shared fixtures of the parallel / cuda tests: one propagation problem per model, the models built
// from their single header with that header's text as device source (as the model plugins do).
#pragma once

#include <cmath>
#include <fstream>
#include <memory>
#include <sens/elements.hpp>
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

// The seed orbit: a = 8300 km, e = 0.49, i = 35, raan = 20, argp = 9, nu = 0 deg.
inline std::vector<double> seed_orbit_state() {
  constexpr double deg = 3.14159265358979323846 / 180.0;
  const auto x = sens::elements_to_cartesian({8300.0, 0.49, 35 * deg, 20 * deg, 9 * deg, 0.0}, 398600.4418);
  return {x.begin(), x.end()};
}
inline double seed_orbit_period() { return 2 * 3.14159265358979323846 * std::sqrt(std::pow(8300.0, 3) / 398600.4418); }

template <class M>
std::shared_ptr<sens::Dynamics> make_model(const std::string& header, const char* type) {
  return std::make_shared<sens::ModelDynamics<M>>(model_source(header), type);
}

inline std::vector<Case> all_cases() {
  using namespace sens::models;
  std::vector<Case> c;
  c.push_back({"two_body",
               make_model<TwoBody>("two_body.hpp", "sens::models::TwoBody"),
               seed_orbit_state(),
               {},
               3 * seed_orbit_period()});
  c.push_back({"two_body_j2",
               make_model<TwoBodyJ2>("two_body_j2.hpp", "sens::models::TwoBodyJ2"),
               seed_orbit_state(),
               {},
               2 * seed_orbit_period()});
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

// max |a - b| / max |b| (the CLI's `validate` measure).
inline double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = std::fabs(a[i] - b[i]);
    if (!(d <= num)) num = d;
    den = std::fmax(den, std::fabs(b[i]));
  }
  if (std::isnan(num)) return num;
  return den == 0 ? (num == 0 ? 0 : INFINITY) : num / den;
}

}  // namespace sens_test
