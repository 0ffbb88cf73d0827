// sens ocp: the NLP of the flipped Radau transcription (dual-number paper Eq. 11-15, 33-43).
//
// Variables, ordered as Eq. 34:   z = ( X_0 | X_1 U_1 | X_2 U_2 | ... | X_n U_n | tf )
// (tf only when the final time is free). Constraints, ordered as Eq. 35 with the cost J passed to
// IPOPT separately as its objective:
//
//   F_i = sum_j D~_ij X_j - k_t f(X_i, U_i) = 0,      k_t = (tf - t0) / 2,  i = 1..n   (Eq. 12)
//   G_i = ( y_k(X_i, U_i) )_k  within the path bounds,                     i = 1..n   (Eq. 13)
//   J   = Phi(X_n, tf) + k_t sum_i w_i y_L(X_i, U_i)                                  (Eq. 11)
//
// Boundary conditions (Eq. 14) and the boxes on states, controls and tf are variable bounds.
//
// The constraint Jacobian is the sum of the paper's three parts (Eq. 37), assembled into ONE
// sparse triplet pattern built once in the constructor:
//   Jac_Ps  the D~ entries, constant, computed once (Eq. 39-40);
//   Jac_Du  per node, -k_t df/d(X_i, U_i) and dy/d(X_i, U_i), by the selected scheme (Eq. 41-42):
//           dual numbers (exact), central differences of 3, 5 or 7 points, or the complex step;
//   Jac_Th  the tf column, dF_i/dtf = -f(X_i, U_i) / 2 (Eq. 43).
// Where Jac_Ps and Jac_Du meet (row F_i,s, column X_i,s) the pattern has one entry holding the sum.
//
// The Hessian of the Lagrangian  sigma J + lambda^T (F, G)  is exact: one HyperDual<w>
// evaluation of the model per node (w = n_s + n_c) gives every second derivative of f and y there.
// It is block diagonal in the nodes (D~ is linear, so it contributes nothing), plus the tf row:
//   d2/dz_i^2   = -k_t sum_s lam_F(i,s) f_s'' + sum_k lam_G(i,k) y_k'' + sigma k_t w_i y_L''
//   d2/dtf dz_i = -1/2 sum_s lam_F(i,s) f_s'  + sigma w_i / 2 y_L'
// and sigma Phi'' on (X_n, tf).
#pragma once

#include <complex>
#include <sens/config.hpp>
#include <sens/ocp/lgr.hpp>
#include <sens/ocp/problem.hpp>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace ocp {

enum class JacobianScheme { dual, cd3, cd5, cd7, complex_step };

// "dual" | "cd3" | "cd5" | "cd7" | "complex-step"; throws Error(invalid_input) naming the accepted
// values otherwise.
[[nodiscard]] JacobianScheme parse_jacobian_scheme(std::string_view s);
[[nodiscard]] const char* to_string(JacobianScheme s) noexcept;

// Scale factors handed to IPOPT (user-scaling): IPOPT works with s_z * z, s_g * g and s_J * J.
struct NlpScaling {
  std::vector<double> variables, constraints;
  double objective = 1.0;
};

class Transcription {
 public:
  Transcription(OcpProblem problem, int nodes, JacobianScheme scheme = JacobianScheme::dual);

  [[nodiscard]] const OcpProblem& problem() const { return m_p; }
  [[nodiscard]] const FlippedRadau& radau() const { return m_lgr; }
  [[nodiscard]] JacobianScheme scheme() const { return m_scheme; }
  void set_scheme(JacobianScheme s) { m_scheme = s; }
  [[nodiscard]] int nodes() const { return m_n; }
  [[nodiscard]] int state_dim() const { return m_ns; }
  [[nodiscard]] int control_dim() const { return m_nc; }
  [[nodiscard]] int path_dim() const { return m_ng; }
  [[nodiscard]] int num_variables() const { return m_nv; }
  [[nodiscard]] int num_constraints() const { return m_nm; }  // F then G (J excluded)

  // Positions in z (Eq. 34): X_i component s (i = 0..n), U_i component c (i = 1..n), tf (-1 when
  // the final time is fixed).
  [[nodiscard]] int index_x(int i, int s) const { return i == 0 ? s : m_ns + (i - 1) * m_w + s; }
  [[nodiscard]] int index_u(int i, int c) const { return m_ns + (i - 1) * m_w + m_ns + c; }
  [[nodiscard]] int index_tf() const { return m_free_tf ? m_nv - 1 : -1; }
  [[nodiscard]] int row_f(int i, int s) const { return (i - 1) * m_ns + s; }
  [[nodiscard]] int row_g(int i, int k) const { return m_n * m_ns + (i - 1) * m_ng + k; }
  [[nodiscard]] double final_time(const double* z) const { return m_free_tf ? z[m_nv - 1] : m_p.tf_hi; }
  [[nodiscard]] double node_time(int i, double tf) const;

  void bounds(double* z_lo, double* z_hi, double* g_lo, double* g_hi) const;

  [[nodiscard]] double objective(const double* z) const;
  void objective_gradient(const double* z, double* grad) const;  // dense, num_variables()
  void constraints(const double* z, double* g) const;            // num_constraints()

  // The whole constraint vector of Eq. 35, C = (J | F | G), 1 + num_constraints() values; the
  // complex overload serves complex-step checks of the assembled derivatives.
  void constraint_vector(const double* z, double* c) const;
  void constraint_vector(const std::complex<double>* z, std::complex<double>* c) const;

  [[nodiscard]] const std::vector<int>& jacobian_rows() const { return m_jrow; }
  [[nodiscard]] const std::vector<int>& jacobian_cols() const { return m_jcol; }
  void jacobian_values(const double* z, double* values) const;

  // Lower triangle (row >= col) of  sigma d2J + sum_r lambda_r d2g_r.
  [[nodiscard]] const std::vector<int>& hessian_rows() const { return m_hrow; }
  [[nodiscard]] const std::vector<int>& hessian_cols() const { return m_hcol; }
  void hessian_values(const double* z, double sigma, const double* lambda, double* values) const;

  // The documented automatic scaling (docs/ocp.md, "Scaling"), from the bounds and the point z.
  [[nodiscard]] NlpScaling automatic_scaling(const double* z) const;

  // The cold start: the problem's InitialGuess sampled at the nodes.
  [[nodiscard]] std::vector<double> cold_start() const;

 private:
  template <class S>
  void node_eval(double t, const S* zi, S* q) const;
  template <class S>
  void constraint_vector_impl(const S* z, S* c) const;
  // q (nq) and dq (nq x w, row-major) at node z_i by the selected scheme.
  void node_jacobian(double t, const double* zi, double* q, double* dq) const;
  // q, dq and the packed Hessians d2q (nq x w(w+1)/2, sym_index order).
  void node_hessian(double t, const double* zi, double* q, double* dq, double* d2q) const;
  void mayer_derivatives(const double* xf, double tf, double* grad, double* hess) const;
  [[nodiscard]] double typical(int var) const;

  OcpProblem m_p;
  int m_n, m_ns, m_nc, m_w, m_ng, m_nl, m_nq, m_no, m_nv, m_nm;
  bool m_free_tf;
  JacobianScheme m_scheme;
  FlippedRadau m_lgr;
  std::vector<int> m_jrow, m_jcol;
  // Positions in the Jacobian values: D~ entries (constant part) and per-node blocks.
  std::vector<int> m_jd_pos;     // for each D~ entry (row F_i,s; column X_j,s), in order i, s, j
  std::vector<int> m_jnode_pos;  // per node i: nq... the F block (ns x w) then the G block (ng x w)
  std::vector<int> m_jtf_pos;    // per node: ns entries of the tf column (free tf)
  std::vector<int> m_hrow, m_hcol;
  std::vector<int> m_hnode_start;                // per node: start of its w(w+1)/2 lower-triangle entries
  std::vector<int> m_htf_start;                  // per node: start of its w tf-row entries (free tf)
  int m_htftf = -1;                              // (tf, tf) entry
  mutable std::vector<double> m_q, m_dq, m_d2q;  // node workspaces
};

}  // namespace ocp
SENS_END_NAMESPACE
