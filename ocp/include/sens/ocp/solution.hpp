// sens ocp: a solved (or stopped) transcription: states and controls at the nodes, their
// Lagrange interpolants, costate estimates, and the paper's discrepancy check.
//
// Costates. With IPOPT's Lagrangian J + Lambda^T F, the flipped Radau covector mapping gives
// the costate at the collocation points as  lambda(t_i) = -Lambda_i / w_i  (i = 1..n), Lambda_i
// the multipliers of the defects F_i and w_i the quadrature weights (Garg et al., Automatica 46,
// 2010, for the Radau family; flipped here, so the final point is a collocation point and the
// transversality condition lambda(tf) = dPhi/dx(tf) holds there). The value at t_0, which is not a
// collocation point, is the costate interpolant (degree n - 1 through the n collocation values)
// extrapolated to tau = -1. Controls at t_0 are extrapolated the same way (paper Sec. II.A).
//
// Discrepancy (paper Fig. 6 and 13): the controls' interpolant is fed to the RK8(7)13M
// integrator from X_0, and the propagated state is compared with X_i at every node; the mean and
// the maximum of |x_prop(t_i) - X_i| over the nodes are reported for each state component.
#pragma once

#include <sens/config.hpp>
#include <sens/dynamics.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens/ocp/lgr.hpp>
#include <sens/ocp/problem.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace ocp {

struct OcpSolution {
  std::string problem;
  int nodes = 0, state_dim = 0, control_dim = 0;
  double t0 = 0.0, tf = 0.0;
  std::vector<double> tau;               // n + 1 pseudospectral times
  std::vector<double> t;                 // n + 1 physical times
  std::vector<double> states;            // (n + 1) x ns, row-major
  std::vector<double> controls;          // (n + 1) x nc; row 0 extrapolated (not an NLP variable)
  std::vector<double> costates;          // (n + 1) x ns; row 0 extrapolated
  std::vector<double> path_multipliers;  // n x (number of path constraints), IPOPT's (unnormalised)
  // IPOPT's bound multipliers z_L, z_U (>= 0) at the solution, for warm starts (docs/ocp.md, "Warm
  // start"): states (n + 1) x ns, controls (n + 1) x nc (row 0 unused, 0), tf. Empty when unknown
  // (e.g. a solution read from a file without them); has_multipliers() says whether costates, path
  // and bound multipliers are all present with consistent sizes.
  std::vector<double> state_bound_lo, state_bound_hi, control_bound_lo, control_bound_hi;
  double tf_bound_lo = 0.0, tf_bound_hi = 0.0;
  [[nodiscard]] bool has_multipliers(int path_dim) const;
  double cost = 0.0;       // J as minimised
  double objective = 0.0;  // the problem's reported objective (see OcpProblem::report)
  int iterations = 0;
  double cpu_seconds = 0.0, wall_seconds = 0.0;
  std::string status = "not solved";
  bool converged = false;
  std::string jacobian, hessian;

  // Rebuild the interpolants after the node data changed (solve() and the JSON readers call it).
  void build_interpolants();
  // State (Lagrange polynomial of degree n through all n + 1 nodes) and control (degree n - 1
  // through the n collocation nodes) at physical time t.
  void state_at(double time, double* x) const;
  void control_at(double time, double* u) const;
  [[nodiscard]] double tau_of(double time) const { return 2.0 * (time - t0) / (tf - t0) - 1.0; }

 private:
  BarycentricInterpolant m_state_interp, m_control_interp;
  std::vector<double> m_control_nodes;  // rows 1..n of controls, contiguous
};

struct Discrepancy {
  std::vector<double> mean, max;   // per state component
  std::vector<double> propagated;  // (n + 1) x ns, the propagated states at the node times
  bool ok = true;                  // false when the integrator stopped early
  std::string message;
};

// Propagates the interpolated optimal controls with RK8(7)13M (relative and absolute tolerances
// `tol`, absolute scaled by each state's magnitude along the solution), node to node.
[[nodiscard]] Discrepancy discrepancy(const OcpProblem& problem, const OcpSolution& sol, double tol = 1e-12);

}  // namespace ocp
SENS_END_NAMESPACE
