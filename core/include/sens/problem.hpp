// sens: what a propagation is asked to do (Problem) and what it returns (Result).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <sens/config.hpp>
#include <sens/integrator/options.hpp>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE

class Dynamics;

// Watches a propagation as it goes: the backends call progress() from the thread that integrates
// the state, every few dozen accepted steps (and about as often in each of several passes, such as
// the perturbed runs of finite differences). Returning false stops the propagation: it then fails
// with Error(cancelled) naming where it stopped. Used by the CLI for its progress line and Ctrl-C.
class Monitor {
 public:
  virtual ~Monitor();
  // t: the time reached, steps: accepted steps so far in this pass.
  virtual bool progress(double t, double t0, double tf, long steps) = 0;

 protected:
  Monitor() = default;
  Monitor(const Monitor&) = default;
  Monitor& operator=(const Monitor&) = default;
};

struct Problem {
  std::vector<double> x0;        // initial state, Dynamics::state_dim() values
  std::vector<double> u;         // controls held constant over the propagation, control_dim() values
  std::vector<double> params;    // model parameters in the order of parameter_specs(); empty: the defaults
  std::vector<std::string> wrt;  // parameters (by name) to differentiate with respect to: Result::dxf_dp
  // Output times along the way, in the direction of propagation and within [t0, tf]: Result::outputs
  // gets the state and the derivatives of the order asked for at each, from the same run.
  std::vector<double> times;
  double t0 = 0.0;
  double tf = 0.0;                             // tf < t0 propagates backwards; tf == t0 returns x0 and identities
  int order = 1;                               // 0: state only, 1: + STM (and dxf/du), 2: + STT
  IntegratorOptions integrator{};              // rtol = atol = 1e-14 by default (the GPU paper's)
  std::map<std::string, std::string> options;  // backend options, KEY=VALUE as given
  bool record_mesh = false;                    // fill Result::mesh_t / mesh_h
  Monitor* monitor = nullptr;                  // progress and cancellation (optional, not owned)
};

// Sets parameter `name` of the model in problem.params (filling in the model's defaults first when
// params is empty); throws Error(not_found) for an unknown name and Error(invalid_input) for a
// value outside the parameter's range.
void set_parameter(Problem& problem, const Dynamics& dynamics, std::string_view name, double value);

// The positions in parameter_specs() of problem.wrt's names; Error(not_found) for an unknown name.
[[nodiscard]] std::vector<int> wrt_indices(const Dynamics& dynamics, const Problem& problem);

// The parameter values a propagation of `problem` uses: problem.params, or the model's defaults
// when it is empty.
[[nodiscard]] std::vector<double> parameter_values(const Dynamics& dynamics, const Problem& problem);

// The state and its derivatives at one output time (Problem::times), keys as in Result.
struct Output {
  double t = 0.0;
  std::vector<double> xf, stm, stt, dxf_du, dxf_dp, d2xf_dz2;
};

// What a propagation gives. A numerical failure (step-size underflow, too many steps, non-finite
// values, a cancellation) is not an exception: status says what happened, message says it in
// words (naming where), t_end is where the integration stopped, and the arrays hold what the
// backend had reached there: the state and, for the backends that integrate in the derivative
// scalar (variational, dual, hyperdual), its derivatives at t_end; empty for the others. Misuse
// (bad input, a missing plugin) throws sens::Error. ok() is status == success; throw_if_failed()
// turns a failure into the IntegrationError it came from, for callers who prefer exceptions.
struct Result {
  IntegrationStatus status = IntegrationStatus::success;
  std::string message;  // empty on success
  double t_end = 0.0;   // tf on success
  [[nodiscard]] bool ok() const noexcept { return status == IntegrationStatus::success; }
  void throw_if_failed() const;

  int n = 0;  // state dimension
  int m = 0;  // control dimension
  int q = 0;  // parameters differentiated with respect to (Problem::wrt, in that order)
  int order = 0;
  double t0 = 0.0, tf = 0.0;
  std::vector<double> xf;      // n
  std::vector<double> stm;     // n*n, row-major: stm[i*n + j] = d xf_i / d x0_j
  std::vector<double> stt;     // n*n*n: stt[i*n*n + j*n + k] = d2 xf_i / dx0_j dx0_k
  std::vector<double> dxf_du;  // n*m: dxf_du[i*m + j] = d xf_i / d u_j (order >= 1, m > 0)
  std::vector<double> dxf_dp;  // n*q: dxf_dp[i*q + j] = d xf_i / d p_wrt[j] (order >= 1, q > 0)
  // Order 2 with controls or wrt (m + q > 0): the second derivatives over the whole input vector
  // z = (x0, u, p_wrt), w = n + m + q: d2xf_dz2[(i*w + j)*w + k] = d2 xf_i / dz_j dz_k. Its x0 block
  // is stt.
  std::vector<double> d2xf_dz2;
  long steps = 0;
  long rejected_steps = 0;
  long rhs_evaluations = 0;            // evaluations of the model's f, in any scalar, over every run made
  double seconds = 0.0;                // the propagation alone (filled by sens::propagate)
  std::vector<double> mesh_t, mesh_h;  // the accepted steps, when Problem::record_mesh
  std::vector<std::string> diagnostics;
  std::vector<Output> outputs;  // one per Problem::times reached, in order

  // Typed views of the flat arrays above (valid while the Result lives and is not resized).
  using MatrixView = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> xf_vector() const {
    return {xf.data(), static_cast<Eigen::Index>(xf.size())};
  }
  [[nodiscard]] MatrixView stm_matrix() const { return view(stm, n, n); }        // d xf / d x0, n x n
  [[nodiscard]] MatrixView dxf_du_matrix() const { return view(dxf_du, n, m); }  // n x m
  [[nodiscard]] MatrixView dxf_dp_matrix() const { return view(dxf_dp, n, q); }  // n x q
  // d2 xf_i / dx0_j dx0_k; no bounds check beyond the debug assertions of std::vector.
  [[nodiscard]] double stt_entry(int i, int j, int k) const {
    return stt[(static_cast<std::size_t>(i) * n + j) * n + k];
  }
  // The n x n slab d2 xf_i / dx0 dx0 (symmetric).
  [[nodiscard]] MatrixView stt_slab(int i) const { return {stt.data() + static_cast<std::size_t>(i) * n * n, n, n}; }

 private:
  static MatrixView view(const std::vector<double>& v, int rows, int cols) {
    return {v.empty() ? nullptr : v.data(), v.empty() ? 0 : rows, v.empty() ? 0 : cols};
  }
};

SENS_END_NAMESPACE
