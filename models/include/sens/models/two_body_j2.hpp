// sens model: two_body_j2, motion about an oblate Earth: point mass plus the J2 zonal harmonic.
//
//   state  x = (r, v), r = (x, y, z) [km], v = (vx, vy, vz) [km/s], Cartesian, body-centred,
//          z along the body's spin (symmetry) axis; time in seconds.
//   params mu     [km^3/s^2]  398600.4418      GM of the Earth (WGS-84 / EGM-96)
//          j2     [-]         1.08262668e-3    second zonal harmonic (EGM-96, unnormalised)
//          radius [km]        6378.137         equatorial radius R (WGS-84)
//
// The potential (per unit mass) is the point mass plus the degree-2 zonal term,
//
//   U(r) = -mu/|r| + (mu J2 R^2 / (2 |r|^3)) (3 z^2/|r|^2 - 1),
//
// and the acceleration a = -grad U is, with k = 3/2 J2 (R/|r|)^2 and s = 5 z^2/|r|^2,
//
//   a_x = -(mu x / |r|^3) (1 + k (1 - s))
//   a_y = -(mu y / |r|^3) (1 + k (1 - s))
//   a_z = -(mu z / |r|^3) (1 + k (3 - s))
//
// (e.g. Vallado, "Fundamentals of Astrodynamics and Applications", Eq. 8-30). The system is
// autonomous and axially symmetric, so the energy |v|^2/2 + U and the z-component of the angular
// momentum, x vy - y vx, are conserved. Written once for every scalar type (see sens/model.hpp).
#pragma once

#include <sens/model.hpp>

SENS_BEGIN_NAMESPACE
namespace models {

struct TwoBodyJ2 {
  static constexpr const char* name = "two_body_j2";
  static constexpr const char* description =
      "two-body motion about an oblate Earth, point mass + J2 zonal term (km, s)";
  static constexpr int state_dim = 6;
  static constexpr int control_dim = 0;
  static constexpr int param_count = 3;
  static constexpr ParamSpec params[param_count] = {
      {"mu", 398600.4418, "km^3/s^2", "gravitational parameter GM of the central body", positive},
      {"j2", 1.08262668e-3, "1", "second zonal harmonic coefficient J2 (unnormalised)"},
      {"radius", 6378.137, "km", "reference (equatorial) radius R of the J2 term", positive}};
  static constexpr StateLayout layout = StateLayout::cartesian_mu;
  static constexpr const char* state_names[state_dim] = {"x", "y", "z", "vx", "vy", "vz"};
  static constexpr const char* state_units[state_dim] = {"km", "km", "km", "km/s", "km/s", "km/s"};

  // P is double, or the scalar T itself when derivatives with respect to parameters are asked for.
  template <class T, class P>
  SENS_HD static void rhs(double /*t*/, const T* x, const T* /*u*/, const P* p, T* dxdt) {
    const P mu = p[0], j2 = p[1], re = p[2];
    const T r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const T r = sqrt(r2);
    const T kepler = -mu / (r2 * r);        // -mu / |r|^3
    const T k = (1.5 * j2 * re * re) / r2;  // 3/2 J2 (R/|r|)^2
    const T s = 5.0 * x[2] * x[2] / r2;     // 5 z^2 / |r|^2
    const T fxy = kepler * (1.0 + k * (1.0 - s));
    const T fz = kepler * (1.0 + k * (3.0 - s));
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = fxy * x[0];
    dxdt[4] = fxy * x[1];
    dxdt[5] = fz * x[2];
  }
};

}  // namespace models
SENS_END_NAMESPACE
