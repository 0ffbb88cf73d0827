// sens ocp: the dual-number paper's two examples (Sec. V), built on the model plugins.
//
// shuttle (model shuttle_reentry; Betts, Practical Methods for Optimal Control, 2nd ed., Ex. 6.1):
//   maximise theta(tf) (the cross-range), free tf in [1000, 4000] s;
//   x(0) = (260000 ft, 0, 0, 25600 ft/s, -1 deg, 90 deg);
//   x(tf): h = 80000 ft, v = 2500 ft/s, gamma = -5 deg (the TAEM interface), the rest free;
//   boxes: h in [0, 300000] ft, phi in [-180, 180] deg, theta in [-89, 89] deg,
//          v in [1, 40000] ft/s, gamma in [-89, 89] deg, psi in [-180, 180] deg,
//          alpha in [-90, 90] deg, beta in [-89, 1] deg;
//   optional path constraint heating_rate <= 70 BTU/ft^2/s (the model's output "heating_rate").
//   Cold start: every state linear in time between x(0) and (80000 ft, 75 deg, 30 deg, 2500 ft/s,
//   -5 deg, 0 deg), alpha = 17 deg, beta = -60 deg, tf = 2000 s.
//   Reported objective: theta(tf) in degrees.
//
// orbit_raising (model orbit_raising; paper Eq. 51-55): maximise the final specific energy
//   E = (v_r^2 + v_t^2) / 2 - mu / r at the fixed tf = 20 from the circular orbit
//   (r, theta, v_r, v_t) = (1, 0, 0, 1); boxes r in [0.5, 10], theta in [-10, 100] rad,
//   v_r, v_t in [-10, 10], delta in [-pi, pi]; x(tf) free.
//   Cold start: the initial circular orbit, r = 1, theta = t, v_r = 0, v_t = 1, delta = 0.
//   Reported objective: E(tf).
#pragma once

#include <memory>
#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/ocp/problem.hpp>
#include <string>
#include <string_view>

SENS_BEGIN_NAMESPACE
class Registry;
namespace ocp {

[[nodiscard]] OcpProblem shuttle_problem(std::shared_ptr<const Dynamics> shuttle_reentry, bool heating_limit);
[[nodiscard]] OcpProblem orbit_raising_problem(std::shared_ptr<const Dynamics> orbit_raising);

// "shuttle" | "orbit_raising", loading the model plugin from the registry. Throws
// Error(invalid_input) naming the accepted problems otherwise.
[[nodiscard]] OcpProblem make_problem(const Registry& registry, std::string_view name, bool heating_limit = true);

}  // namespace ocp
SENS_END_NAMESPACE
