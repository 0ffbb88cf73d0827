// drag: two-body motion with exponential atmospheric drag, written as a user outside the sens tree
// writes a model (CMakeLists.txt beside this file builds it into sens-model-drag.so).
//
//   state   x = (r, v), r = (x, y, z) [km], v = (vx, vy, vz) [km/s], Cartesian, Earth-centred
//           inertial; time in seconds
//   rhs     dr/dt = v
//           dv/dt = -mu r / |r|^3 - k(|r|) |v| v,   k = rho / (2 bc)   (drag opposes the velocity)
//           rho(|r|) = rho0 exp(-(|r| - r0) / h)    (one exponential about the reference radius r0)
//
// Units: km, kg, s, except that rho0 and bc are given in the units tables quote them in, kg/m^3
// and kg/m^2; their ratio is in 1/m, so k [1/km] = 1000 rho / (2 bc). The atmosphere does not
// rotate. Defaults, for a low Earth orbit about 400 km up:
//   mu   = 398600.4418 km^3/s^2   Earth's GM
//   bc   = 50 kg/m^2              ballistic coefficient m / (C_D A), e.g. 500 kg, C_D = 2.2, 4.5 m^2
//   rho0 = 3.725e-12 kg/m^3       density at 400 km altitude   } Vallado, Fundamentals of Astrodynamics
//   h    = 58.515 km              its scale height there       } and Applications, Table 8-4
//   r0   = 6778.137 km            where rho = rho0: 400 km above the equatorial radius 6378.137 km
//
// Drag is not Hamiltonian: the flow contracts phase-space volume. By Liouville's formula
// d(ln det Phi)/dt = div f = trace(d(-k |v| v)/dv) = -4 k |v| (k depends on r only, which adds no
// trace), so det Phi = exp(-integral of 4 k |v| dt) < 1: about 1 - 6.3e-6 over one revolution of
// the circular 400 km orbit (k = 3.7e-11 /km, |v| = 7.67 km/s, 5554 s).
//
// Written once for every scalar type T (double, complex, dual, hyper-dual) and for the GPU, so it
// includes nothing but sens/model.hpp (the `cuda` backend compiles this text with NVRTC).
#pragma once

#include <sens/model.hpp>

namespace example {

struct Drag {
  static constexpr const char* name = "drag";
  static constexpr const char* description = "two-body motion with exponential atmospheric drag (km, kg, s)";
  static constexpr int state_dim = 6;
  // Optional for the CPU backends (the defaults are 0 controls and the length of params[]), but
  // the `cuda` backend's kernels read both (docs/models.md).
  static constexpr int control_dim = 0;
  static constexpr int param_count = 5;
  static constexpr sens::ParamSpec params[param_count] = {
      {"mu", 398600.4418, "km^3/s^2", "gravitational parameter GM of the Earth", sens::positive},
      {"bc", 50.0, "kg/m^2", "ballistic coefficient m / (C_D A)", sens::positive},
      {"rho0", 3.725e-12, "kg/m^3", "atmospheric density at the reference radius r0", sens::non_negative},
      {"r0", 6778.137, "km", "reference radius (400 km altitude)", sens::positive},
      {"h", 58.515, "km", "density scale height", sens::positive}};
  static constexpr sens::StateLayout layout = sens::StateLayout::cartesian_mu;  // `sens --elements` works
  static constexpr const char* state_names[state_dim] = {"x", "y", "z", "vx", "vy", "vz"};
  static constexpr const char* state_units[state_dim] = {"km", "km", "km", "km/s", "km/s", "km/s"};

  // P is double, or T itself when derivatives with respect to the parameters are asked for.
  template <class T, class P>
  SENS_HD static void rhs(double /*t*/, const T* x, const T* /*u*/, const P* p, T* dxdt) {
    const P mu = p[0], bc = p[1], rho0 = p[2], r0 = p[3], h = p[4];
    const T r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    const T r = sqrt(r2);
    const T v = sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5]);
    const T rho = rho0 * exp(-(r - r0) / h);  // kg/m^3
    const T kv = 500.0 * rho / bc * v;        // k |v| [1/s], k = 1000 [m/km] rho / (2 bc)
    const T g = -mu / (r2 * r);               // -mu / |r|^3
    dxdt[0] = x[3];
    dxdt[1] = x[4];
    dxdt[2] = x[5];
    dxdt[3] = g * x[0] - kv * x[3];
    dxdt[4] = g * x[1] - kv * x[4];
    dxdt[5] = g * x[2] - kv * x[5];
  }
};

}  // namespace example
