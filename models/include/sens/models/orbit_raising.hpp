// sens model: orbit_raising, planar motion about a point mass under a constant thrust
// acceleration of fixed magnitude and steerable direction (the low-thrust orbit-raising problem
// of the dual-number paper, D'Onofrio, Sagliano, Arslantas, Eq. 51-54).
//
//   state    x = (r, theta, v_r, v_t): radius [LU], polar angle (true anomaly) [rad], radial and
//            tangential (local-horizontal, in the direction of increasing theta) speed [LU/TU]
//   control  u = (beta): thrust angle [rad], measured from the local horizontal (the tangential
//            direction) towards the outward radial direction, as the paper's delta: beta = 0 is
//            purely tangential thrust, beta = pi/2 purely radial (outward).
//   params   thrust = 0.01 [LU/TU^2]  the constant thrust acceleration T (the paper's "specific
//                                     force", Sec. V.B)
//            mu     = 1    [LU^3/TU^2] gravitational parameter, canonical units
//
// Equations (polar coordinates, inertial):
//   dr/dt     = v_r                                        (Eq. 51)
//   dtheta/dt = v_t / r                                    (Eq. 52)
//   dv_r/dt   = v_t^2 / r - mu / r^2 + T sin(beta)         (Eq. 53)
//   dv_t/dt   = -v_r v_t / r + T cos(beta)                 (Eq. 54)
//
// The specific energy E = (v_r^2 + v_t^2)/2 - mu/r therefore changes at the rate of the thrust's
// power, dE/dt = T (v_r sin(beta) + v_t cos(beta)); with T = 0 the equations are Kepler's.
// The paper's cost (Eq. 55) maximises E(t_f). Written once for every scalar type.
#pragma once

#include <sens/model.hpp>

SENS_BEGIN_NAMESPACE
namespace models {

struct OrbitRaising {
  static constexpr const char* name = "orbit_raising";
  static constexpr const char* description =
      "planar orbit raising under constant thrust acceleration, polar coordinates, canonical units";
  static constexpr int state_dim = 4;
  static constexpr int control_dim = 1;
  static constexpr int param_count = 2;
  static constexpr ParamSpec params[param_count] = {
      {"thrust", 0.01, "LU/TU^2", "constant thrust acceleration T", non_negative},
      {"mu", 1.0, "LU^3/TU^2", "gravitational parameter of the central body", positive}};
  static constexpr StateLayout layout = StateLayout::generic;
  static constexpr const char* state_names[state_dim] = {"r", "theta", "v_r", "v_t"};
  static constexpr const char* state_units[state_dim] = {"LU", "rad", "LU/TU", "LU/TU"};
  static constexpr const char* control_names[control_dim] = {"delta"};
  static constexpr const char* control_units[control_dim] = {"rad"};

  // P is double, or the scalar T itself when derivatives with respect to parameters are asked for.
  template <class T, class P>
  SENS_HD static void rhs(double /*t*/, const T* x, const T* u, const P* p, T* dxdt) {
    const P thrust = p[0], mu = p[1];
    const T& r = x[0];
    const T& vr = x[2];
    const T& vt = x[3];
    const T& beta = u[0];
    dxdt[0] = vr;                                               // Eq. 51
    dxdt[1] = vt / r;                                           // Eq. 52
    dxdt[2] = vt * vt / r - mu / (r * r) + thrust * sin(beta);  // Eq. 53
    dxdt[3] = -vr * vt / r + thrust * cos(beta);                // Eq. 54
  }
};

}  // namespace models
SENS_END_NAMESPACE
