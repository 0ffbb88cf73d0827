// A sens model: Earth orbit perturbed by the Moon, the Moon on a circular orbit.
//
//   state  x = (r, v) in km and km/s, Earth-centred, in an inertial frame whose x-y plane is the
//          Moon's orbital plane, the Moon on the x-axis at t = 0.
//   params mu, mu_moon: the gravitational parameters of the Earth and the Moon (km^3/s^2);
//          d: the radius of the Moon's orbit (km), traversed at n = sqrt((mu + mu_moon) / d^3).
//
// With r_m(t) = d (cos n t, sin n t, 0) and s = r_m - r the Moon seen from the spacecraft, the
// acceleration is the Earth's attraction plus the Moon's, less the Moon's attraction on the Earth
// (the frame is the Earth's, which the Moon accelerates too):
//
//   a = -mu r / |r|^3 + mu_moon (s / |s|^3 - r_m / d^3)
//
// The defaults: mu of the two_body model, mu_moon = 4902.800066 km^3/s^2 (JPL's DE
// ephemerides), d = 384400 km (the Moon's mean distance).
#pragma once

#include <sens/model.hpp>

namespace tutorial {

// [struct]
struct LunarPerturbation {
  static constexpr const char* name = "lunar_perturbation";
  static constexpr const char* description = "Earth orbit perturbed by the Moon on a circular orbit (km, s)";
  static constexpr int state_dim = 6;
  static constexpr int control_dim = 0;  // the cuda backend reads control_dim and param_count
  static constexpr int param_count = 3;
  static constexpr sens::ParamSpec params[param_count] = {
      {"mu", 398600.4418, "km^3/s^2", "gravitational parameter GM of the Earth", sens::positive},
      {"mu_moon", 4902.800066, "km^3/s^2", "gravitational parameter GM of the Moon", sens::non_negative},
      {"d", 384400.0, "km", "radius of the Moon's circular orbit", sens::positive}};
  static constexpr sens::StateLayout layout = sens::StateLayout::cartesian_mu;  // --elements works
  static constexpr const char* state_names[state_dim] = {"x", "y", "z", "vx", "vy", "vz"};
  static constexpr const char* state_units[state_dim] = {"km", "km", "km", "km/s", "km/s", "km/s"};

  template <class T, class P>
  SENS_HD static void rhs(double t, const T* x, const T* /*u*/, const P* p, T* dxdt) {
    const P mu = p[0], mu_moon = p[1], d = p[2];
    const P n = sqrt((mu + mu_moon) / (d * d * d));  // the Moon's mean motion [1/s]
    const P xm = d * cos(n * t), ym = d * sin(n * t);
    const P km = mu_moon / (d * d * d);  // the Moon's pull on the Earth, over |r_m|
    const T r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const T g = -mu / (r2 * sqrt(r2));
    const T sx = xm - x[0], sy = ym - x[1], sz = -x[2];  // s = r_m - r
    const T s2 = sx * sx + sy * sy + sz * sz;
    const T k = mu_moon / (s2 * sqrt(s2));
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = g * x[0] + k * sx - km * xm;
    dxdt[4] = g * x[1] + k * sy - km * ym;
    dxdt[5] = g * x[2] + k * sz;
  }
};
// [/struct]

}  // namespace tutorial
