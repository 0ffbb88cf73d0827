// The reference orbit of the tests: the GPU paper's Table 1 orbit about the Earth,
//   a = 8300 km, e = 0.49, i = 35 deg, RAAN = 20 deg, argp = 9 deg, nu = 0 (periapsis),
// with mu = 398600.4418 km^3/s^2 (the two_body model's default), and its Keplerian period.
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <sens/elements.hpp>
#include <vector>

namespace sens_test {

inline constexpr double kMu = 398600.4418;  // km^3/s^2, the two_body default

// The orbit's elements as the paper gives them (angles in degrees).
struct SeedOrbit {
  double a, e, i_deg, raan_deg, argp_deg, nu_deg;
};
inline constexpr SeedOrbit seed_orbit{8300.0, 0.49, 35.0, 20.0, 9.0, 0.0};

// The elements in radians (degrees times pi / 180, as `sens --elements` converts them).
inline sens::OrbitalElements seed_elements() {
  constexpr double deg = std::numbers::pi / 180.0;
  return {seed_orbit.a,
          seed_orbit.e,
          seed_orbit.i_deg * deg,
          seed_orbit.raan_deg * deg,
          seed_orbit.argp_deg * deg,
          seed_orbit.nu_deg * deg};
}

// The Cartesian state (km, km/s) at periapsis.
inline std::array<double, 6> seed_state_array() { return sens::elements_to_cartesian(seed_elements(), kMu); }
inline std::vector<double> seed_state() {
  const std::array<double, 6> x = seed_state_array();
  return {x.begin(), x.end()};
}

// The Keplerian period 2 pi sqrt(a^3 / mu), in seconds (about 7525 s).
inline double seed_period() {
  const double a = seed_orbit.a;
  return 2.0 * std::numbers::pi * std::sqrt(a * a * a / kMu);
}

}  // namespace sens_test
