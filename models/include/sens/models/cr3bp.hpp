// sens model: cr3bp, the circular restricted three-body problem.
//
//   state  x = (x, y, z, vx, vy, vz), nondimensional, in the frame rotating with the primaries
//          about their barycentre: unit length = distance between the primaries, unit time =
//          1 / (their orbital rate), so the period of the primaries is 2 pi.
//   param  mu = m2 / (m1 + m2), default 0.01215058560962404 (Earth-Moon). The larger primary
//          (mass 1 - mu) sits at (-mu, 0, 0), the smaller (mass mu) at (1 - mu, 0, 0).
//
// With r1 = |(x + mu, y, z)| and r2 = |(x - 1 + mu, y, z)| and the pseudo-potential
//
//   Omega(x, y, z) = (x^2 + y^2)/2 + (1 - mu)/r1 + mu/r2,
//
// the equations of motion are (Szebehely, "Theory of Orbits", 1967, ch. 1)
//
//   ax =  2 vy + dOmega/dx =  2 vy + x - (1 - mu)(x + mu)/r1^3 - mu (x - 1 + mu)/r2^3
//   ay = -2 vx + dOmega/dy = -2 vx + y - (1 - mu) y/r1^3       - mu y/r2^3
//   az =         dOmega/dz =           - (1 - mu) z/r1^3       - mu z/r2^3
//
// The Jacobi constant C = 2 Omega - |v|^2 is conserved, and the flow is Hamiltonian, so every STM
// is symplectic (det = 1, eigenvalues in reciprocal pairs). Written once for every scalar type.
#pragma once

#include <sens/model.hpp>

SENS_BEGIN_NAMESPACE
namespace models {

struct Cr3bp {
  static constexpr const char* name = "cr3bp";
  static constexpr const char* description =
      "circular restricted three-body problem, rotating barycentric frame, nondimensional";
  static constexpr int state_dim = 6;
  static constexpr int control_dim = 0;
  static constexpr int param_count = 1;
  static constexpr ParamSpec params[param_count] = {{"mu", 0.01215058560962404, "1",
                                                     "mass ratio m2 / (m1 + m2) of the primaries (Earth-Moon)",
                                                     ParamRange{0.0, 0.5, true, false}}};
  static constexpr StateLayout layout = StateLayout::generic;
  static constexpr const char* state_names[state_dim] = {"x", "y", "z", "vx", "vy", "vz"};
  static constexpr const char* state_units[state_dim] = {"LU", "LU", "LU", "LU/TU", "LU/TU", "LU/TU"};

  // P is double, or the scalar T itself when the derivatives with respect to mu are asked for.
  template <class T, class P>
  SENS_HD static void rhs(double /*t*/, const T* x, const T* /*u*/, const P* p, T* dxdt) {
    const P mu = p[0];
    const T dx1 = x[0] + mu;          // from the larger primary
    const T dx2 = x[0] - (1.0 - mu);  // from the smaller primary
    const T yz2 = x[1] * x[1] + x[2] * x[2];
    const T r1sq = dx1 * dx1 + yz2;
    const T r2sq = dx2 * dx2 + yz2;
    const T k1 = (1.0 - mu) / (r1sq * sqrt(r1sq));  // (1 - mu) / r1^3
    const T k2 = mu / (r2sq * sqrt(r2sq));          // mu / r2^3
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = 2.0 * x[4] + x[0] - k1 * dx1 - k2 * dx2;
    dxdt[4] = -2.0 * x[3] + x[1] - (k1 + k2) * x[1];
    dxdt[5] = -(k1 + k2) * x[2];
  }
};

}  // namespace models
SENS_END_NAMESPACE
