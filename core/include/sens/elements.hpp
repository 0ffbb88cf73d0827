// sens: classical orbital elements <-> Cartesian position and velocity.
#pragma once

#include <array>
#include <sens/config.hpp>

SENS_BEGIN_NAMESPACE

// Angles in radians. a < 0 for hyperbolic orbits (e > 1); parabolic orbits (e == 1) are refused.
struct OrbitalElements {
  double a = 0.0;     // semi-major axis
  double e = 0.0;     // eccentricity
  double i = 0.0;     // inclination
  double raan = 0.0;  // right ascension (longitude) of the ascending node
  double argp = 0.0;  // argument of periapsis
  double nu = 0.0;    // true anomaly
};

// Throws Error(invalid_input) naming the bad element: non-finite values, e < 0, e == 1, a of the
// wrong sign for e, mu <= 0, or a true anomaly beyond the hyperbola's asymptote.
[[nodiscard]] std::array<double, 6> elements_to_cartesian(const OrbitalElements& el, double mu);
// Singular cases (circular: argp = 0 and nu measured from the node; equatorial: raan = 0) are
// resolved by convention and documented in the implementation.
[[nodiscard]] OrbitalElements cartesian_to_elements(const std::array<double, 6>& x, double mu);

SENS_END_NAMESPACE
