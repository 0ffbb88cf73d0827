// Shared helpers of the physics tests: propagation of the reference orbit
// (sens_test/reference_orbit.hpp) with `variational`; comparisons from sens_test/compare.hpp.
#pragma once

#include <cmath>
#include <map>
#include <numbers>
#include <sens/backends/variational.hpp>
#include <sens/engine.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <sens_in_tree/in_tree.hpp>
#include <string>
#include <vector>

#include "sens_test/compare.hpp"
#include "sens_test/owned_backend.hpp"
#include "sens_test/reference_orbit.hpp"

namespace sens_test {

using Vec = std::vector<double>;
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

inline const sens::Dynamics& two_body() {
  static const sens::Dynamics& d = sens_in_tree::model("two_body");
  return d;
}

inline sens::Result propagate_variational(const Vec& x0, double tf, int order, double tol = 1e-14,
                                          const std::map<std::string, std::string>& options = {},
                                          sens::Method method = sens::Method::rk87) {
  sens::Problem pb;
  pb.x0 = x0;
  pb.t0 = 0.0;
  pb.tf = tf;
  pb.order = order;
  pb.integrator.rtol = pb.integrator.atol = tol;
  pb.integrator.method = method;
  pb.options = options;
  return sens::propagate(two_body(), *sens::backends::variational::create(), pb);
}

// The seed orbit propagated `revs` periods with STM and STT at rtol = atol = 1e-14, computed once
// per process and number of revolutions.
inline const sens::Result& seed_run(int revs) {
  static std::map<int, sens::Result> cache;
  auto it = cache.find(revs);
  if (it == cache.end()) {
    it = cache.emplace(revs, propagate_variational(seed_state(), revs * seed_period(), 2)).first;
  }
  return it->second;
}

}  // namespace sens_test
