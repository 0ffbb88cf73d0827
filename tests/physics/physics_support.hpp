// Shared helpers of the physics tests: the seed orbit, propagation with `variational`, and the
// relative difference used throughout (max |a - b| / max |b|, as `sens validate` reports it).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <sens/backends/variational.hpp>
#include <sens/elements.hpp>
#include <sens/engine.hpp>
#include <sens/model_adapter.hpp>
#include <sens/models/two_body.hpp>
#include <string>
#include <vector>

#include "owned_backend.hpp"

namespace sens_test {

using Vec = std::vector<double>;
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;
constexpr double kMu = 398600.4418;  // km^3/s^2, the two_body default

// The seed's Table 1 orbit: a = 8300 km, e = 0.49, i = 35, RAAN = 20, argp = 9, nu = 0 deg.
inline std::array<double, 6> seed_state() {
  sens::OrbitalElements el;
  el.a = 8300.0;
  el.e = 0.49;
  el.i = 35.0 * deg;
  el.raan = 20.0 * deg;
  el.argp = 9.0 * deg;
  el.nu = 0.0;
  return sens::elements_to_cartesian(el, kMu);
}

// Keplerian period of the seed orbit, 2 pi sqrt(a^3 / mu).
inline double seed_period() { return 2.0 * pi * std::sqrt(8300.0 * 8300.0 * 8300.0 / kMu); }

inline const sens::Dynamics& two_body() {
  static const sens::ModelDynamics<sens::models::TwoBody> d;
  return d;
}

inline sens::Result propagate_variational(const Vec& x0, double tf, int order, double tol = 1e-14,
                                          const std::map<std::string, std::string>& options = {}) {
  sens::Problem pb;
  pb.x0 = x0;
  pb.t0 = 0.0;
  pb.tf = tf;
  pb.order = order;
  pb.integrator.rtol = pb.integrator.atol = tol;
  pb.options = options;
  return sens::propagate(two_body(), *sens::backends::variational::create(), pb);
}

// The seed orbit propagated `revs` periods with STM and STT at rtol = atol = 1e-14, computed once
// per process and number of revolutions.
inline const sens::Result& seed_run(int revs) {
  static std::map<int, sens::Result> cache;
  auto it = cache.find(revs);
  if (it == cache.end()) {
    const std::array<double, 6> x0 = seed_state();
    it = cache.emplace(revs, propagate_variational(Vec(x0.begin(), x0.end()), revs * seed_period(), 2)).first;
  }
  return it->second;
}

// max |a - b| / max |b|.
inline double rel_diff(const Vec& a, const Vec& b) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    num = std::max(num, std::abs(a[i] - b[i]));
    den = std::max(den, std::abs(b[i]));
  }
  return den > 0.0 ? num / den : num;
}

inline double max_abs(const Vec& a) {
  double m = 0.0;
  for (double v : a) m = std::max(m, std::abs(v));
  return m;
}

}  // namespace sens_test
