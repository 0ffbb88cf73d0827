// sens model: shuttle_reentry, the space shuttle's atmospheric entry over a spherical,
// non-rotating Earth (Betts, "Practical Methods for Optimal Control and Estimation Using Nonlinear
// Programming", 2nd ed., SIAM 2010, Example 6.1, maximum cross-range; the same dynamics are the
// dual-number paper's Eq. 44-49, D'Onofrio, Sagliano, Arslantas).
//
//   state    x = (h, phi, theta, v, gamma, psi)
//              h      altitude above the spherical Earth [ft]
//              phi    longitude [rad]
//              theta  latitude [rad]
//              v      speed (Earth-relative) [ft/s]
//              gamma  flight-path angle, positive above the local horizontal [rad]
//              psi    azimuth (heading), from north towards east: psi = 90 deg flies due east [rad]
//   control  u = (alpha, beta)
//              alpha  angle of attack [rad]
//              beta   bank angle [rad]
//   time     seconds
//
// Equations of motion (the paper's numbering; Betts Example 6.1 has the same six):
//   dh/dt     = v sin(gamma)                                                   (Eq. 44)
//   dphi/dt   = v sin(psi) cos(gamma) / (r cos(theta))                         (Eq. 45)
//   dtheta/dt = (v / r) cos(gamma) cos(psi)                                    (Eq. 46)
//   dv/dt     = -D/m - g sin(gamma)                                            (Eq. 47)
//   dgamma/dt = L cos(beta) / (m v) + cos(gamma) (v/r - g/v)                   (Eq. 48)
//   dpsi/dt   = L sin(beta) / (m v cos(gamma))
//               + v cos(gamma) sin(psi) sin(theta) / (r cos(theta))            (Eq. 49)
// with the models of Betts Example 6.1:
//   r     = h + Re                                  geocentric radius [ft]
//   g     = mu / r^2                                gravity, inverse square [ft/s^2]
//   rho   = rho0 exp(-h / h_r)                      exponential atmosphere [slug/ft^3]
//   m     = weight / g0                             mass [slug]
//   L     = 1/2 C_L S rho v^2,  D = 1/2 C_D S rho v^2          lift and drag [lb]
//   C_L   = a0 + a1 alpha_hat                                  lift coefficient
//   C_D   = b0 + b1 alpha_hat + b2 alpha_hat^2                 drag coefficient
//   alpha_hat = 180 alpha / pi                      angle of attack in DEGREES (the fits are in deg)
// and the heating rate at the wing's leading edge (heating_rate() below, for the path constraint
// q <= 70 BTU/ft^2/s of the optimal-control problem):
//   q     = q_a q_r                                                    [BTU/ft^2/s]
//   q_a   = c0 + c1 alpha_hat + c2 alpha_hat^2 + c3 alpha_hat^3
//   q_r   = 17700 sqrt(rho) (0.0001 v)^3.07
// Note: the paper prints the q_r factor as 1770; Betts has 17700, the value that makes the
// 70 BTU/ft^2/s bound matter at all (with 17700, q = 52 at the initial state and about 80 at
// 230000 ft, 24000 ft/s, alpha = 17 deg; with 1770 it would never exceed 10), so 17700 is used.
//
// Parameters (defaults from Betts Example 6.1, English engineering units; all in params[] below):
//   weight = 203000 lb            vehicle weight          g0   = 32.174 ft/s^2  standard gravity
//   S      = 2690 ft^2            aerodynamic reference area
//   a0 = -0.20704, a1 = 0.029244 (per deg)                               lift-coefficient fit
//   b0 = 0.07854, b1 = -0.61592e-2 (per deg), b2 = 0.621408e-3 (per deg^2) drag-coefficient fit
//   c0 = 1.0672181, c1 = -0.19213774e-1, c2 = 0.21286289e-3, c3 = -0.10117249e-5 (per deg^k)
//                                                                        heating-rate fit
//   mu     = 0.14076539e17 ft^3/s^2  Earth's GM           Re   = 20902900 ft    Earth's radius
//   rho0   = 0.002378 slug/ft^3      sea-level density    h_r  = 23800 ft      density scale height
// Betts' initial state: h = 260000 ft, phi = 0, theta = 0, v = 25600 ft/s, gamma = -1 deg,
// psi = 90 deg (the terminal one: h = 80000 ft, v = 2500 ft/s, gamma = -5 deg).
//
// Singular at v = 0, cos(gamma) = 0 and cos(theta) = 0 (the poles); the entry never gets there.
// Written once for every scalar type (see sens/model.hpp).
#pragma once

#include <sens/model.hpp>

SENS_BEGIN_NAMESPACE
namespace models {

struct ShuttleReentry {
  static constexpr const char* name = "shuttle_reentry";
  static constexpr const char* description = "space shuttle atmospheric entry, Betts Example 6.1 (ft, slug, s, rad)";
  static constexpr int state_dim = 6;
  static constexpr int control_dim = 2;
  static constexpr int param_count = 16;

  // Indices into params[] / p.
  enum Param : int {
    p_weight,
    p_g0,
    p_s,
    p_a0,
    p_a1,
    p_b0,
    p_b1,
    p_b2,
    p_c0,
    p_c1,
    p_c2,
    p_c3,
    p_mu,
    p_re,
    p_rho0,
    p_hr
  };
  static constexpr ParamSpec params[param_count] = {
      {"weight", 203000.0, "lb", "vehicle weight (Betts Ex. 6.1); mass = weight / g0", positive},
      {"g0", 32.174, "ft/s^2", "standard gravity converting weight to mass (Betts Ex. 6.1)", positive},
      {"S", 2690.0, "ft^2", "aerodynamic reference area (Betts Ex. 6.1)", positive},
      {"a0", -0.20704, "1", "lift coefficient C_L = a0 + a1 alpha_hat, alpha_hat in deg (Betts Ex. 6.1)"},
      {"a1", 0.029244, "1/deg", "lift-curve slope of C_L (Betts Ex. 6.1)"},
      {"b0", 0.07854, "1", "drag coefficient C_D = b0 + b1 alpha_hat + b2 alpha_hat^2 (Betts Ex. 6.1)"},
      {"b1", -0.61592e-2, "1/deg", "linear term of C_D (Betts Ex. 6.1)"},
      {"b2", 0.621408e-3, "1/deg^2", "quadratic term of C_D (Betts Ex. 6.1)"},
      {"c0", 1.0672181, "1", "heating factor q_a = c0 + c1 a + c2 a^2 + c3 a^3, a = alpha_hat in deg (Betts Ex. 6.1)"},
      {"c1", -0.19213774e-1, "1/deg", "linear term of q_a (Betts Ex. 6.1)"},
      {"c2", 0.21286289e-3, "1/deg^2", "quadratic term of q_a (Betts Ex. 6.1)"},
      {"c3", -0.10117249e-5, "1/deg^3", "cubic term of q_a (Betts Ex. 6.1)"},
      {"mu", 0.14076539e17, "ft^3/s^2", "Earth's gravitational parameter, g = mu / r^2 (Betts Ex. 6.1)", positive},
      {"Re", 20902900.0, "ft", "Earth's radius, r = h + Re (Betts Ex. 6.1)", positive},
      {"rho0", 0.002378, "slug/ft^3", "sea-level density, rho = rho0 exp(-h / h_r) (Betts Ex. 6.1)", non_negative},
      {"h_r", 23800.0, "ft", "density scale height (Betts Ex. 6.1)", positive}};
  static constexpr StateLayout layout = StateLayout::generic;
  static constexpr const char* state_names[state_dim] = {"h", "phi", "theta", "v", "gamma", "psi"};
  static constexpr const char* state_units[state_dim] = {"ft", "rad", "rad", "ft/s", "rad", "rad"};
  static constexpr const char* control_names[control_dim] = {"alpha", "beta"};
  static constexpr const char* control_units[control_dim] = {"rad", "rad"};

  // P is double, or the scalar T itself when derivatives with respect to parameters are asked for.
  template <class T, class P>
  SENS_HD static void rhs(double /*t*/, const T* x, const T* u, const P* p, T* dxdt) {
    const T& h = x[0];
    const T& theta = x[2];
    const T& v = x[3];
    const T& gamma = x[4];
    const T& psi = x[5];
    const T& alpha = u[0];
    const T& beta = u[1];

    const double deg_per_rad = 57.29577951308232;  // 180 / pi
    const P mass = p[p_weight] / p[p_g0];
    const T r = h + p[p_re];
    const T g = p[p_mu] / (r * r);
    const T rho = p[p_rho0] * exp(-h / p[p_hr]);
    const T ahat = deg_per_rad * alpha;
    const T cl = p[p_a0] + p[p_a1] * ahat;
    const T cd = p[p_b0] + (p[p_b1] + p[p_b2] * ahat) * ahat;
    const T qbar_s = 0.5 * p[p_s] * rho * v * v;  // dynamic pressure times S
    const T lift = cl * qbar_s;
    const T drag = cd * qbar_s;

    const T sg = sin(gamma), cg = cos(gamma);
    const T sp = sin(psi), cp = cos(psi);
    const T st = sin(theta), ct = cos(theta);
    const T v_over_r = v / r;

    dxdt[0] = v * sg;                                                             // Eq. 44
    dxdt[1] = v_over_r * sp * cg / ct;                                            // Eq. 45
    dxdt[2] = v_over_r * cg * cp;                                                 // Eq. 46
    dxdt[3] = -drag / mass - g * sg;                                              // Eq. 47
    dxdt[4] = lift * cos(beta) / (mass * v) + cg * (v_over_r - g / v);            // Eq. 48
    dxdt[5] = lift * sin(beta) / (mass * v * cg) + v_over_r * cg * sp * st / ct;  // Eq. 49
  }

  // Heating rate q = q_a q_r [BTU/ft^2/s] at state x and controls u (Betts Ex. 6.1).
  template <class T, class P>
  SENS_HD static T heating_rate(const T* x, const T* u, const P* p) {
    const T& h = x[0];
    const T& v = x[3];
    const double deg_per_rad = 57.29577951308232;  // 180 / pi
    const T ahat = deg_per_rad * u[0];
    const T rho = p[p_rho0] * exp(-h / p[p_hr]);
    const T qa = p[p_c0] + (p[p_c1] + (p[p_c2] + p[p_c3] * ahat) * ahat) * ahat;
    const T qr = 17700.0 * sqrt(rho) * pow(0.0001 * v, 3.07);
    return qa * qr;
  }

  // The model's outputs (sens/model.hpp): the heating rate, for the path constraint q <= q_max.
  static constexpr int output_dim = 1;
  static constexpr const char* output_names[output_dim] = {"heating_rate"};
  template <class T, class P>
  SENS_HD static void outputs(double /*t*/, const T* x, const T* u, const P* p, T* y) {
    y[0] = heating_rate(x, u, p);
  }
};

}  // namespace models
SENS_END_NAMESPACE
