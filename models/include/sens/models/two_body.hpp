// sens model: two_body, Keplerian motion about a point mass.
//
//   state  x = (r, v), r = (x, y, z) [km], v = (vx, vy, vz) [km/s], Cartesian, inertial
//   rhs    dr/dt = v,  dv/dt = -mu r / |r|^3
//   param  mu [km^3/s^2], default 398600.4418 (Earth, WGS-84 / EGM-96 value)
// Time in seconds. Written once for every scalar type (see sens/model.hpp).
#pragma once

#include <sens/model.hpp>

SENS_BEGIN_NAMESPACE
namespace models {

struct TwoBody {
  static constexpr const char* name = "two_body";
  static constexpr const char* description = "Keplerian two-body motion about a point mass (km, s)";
  static constexpr int state_dim = 6;
  static constexpr int control_dim = 0;
  static constexpr int param_count = 1;
  static constexpr ParamSpec params[param_count] = {
      {"mu", 398600.4418, "km^3/s^2", "gravitational parameter GM of the central body", positive}};
  static constexpr StateLayout layout = StateLayout::cartesian_mu;
  static constexpr const char* state_names[state_dim] = {"x", "y", "z", "vx", "vy", "vz"};
  static constexpr const char* state_units[state_dim] = {"km", "km", "km", "km/s", "km/s", "km/s"};

  // P is double, or the scalar T itself when the derivatives with respect to mu are asked for.
  template <class T, class P>
  SENS_HD static void rhs(double /*t*/, const T* x, const T* /*u*/, const P* p, T* dxdt) {
    const T r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const T r = sqrt(r2);
    const T k = -p[0] / (r2 * r);  // -mu / |r|^3
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = k * x[0];
    dxdt[4] = k * x[1];
    dxdt[5] = k * x[2];
  }
};

}  // namespace models
SENS_END_NAMESPACE
