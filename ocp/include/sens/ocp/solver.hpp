// sens ocp: solving the transcription with IPOPT (through its C++ TNLP interface).
//
// IPOPT receives the NLP of transcription.hpp: the objective J, the constraints (F | G), the
// sparse Jacobian (pattern built once, Eq. 37), and, with hessian = exact, the exact Hessian of the
// Lagrangian from hyper-dual numbers; with hessian = lbfgs IPOPT's limited-memory quasi-Newton
// approximation is used instead (the paper's setting). Scaling: the automatic scaling of
// Transcription::automatic_scaling is handed to IPOPT as user scaling (nlp_scaling_method =
// user-scaling); pass nlp_scaling_method=gradient-based to use IPOPT's own instead.
//
// Defaults set here (each may be overridden by the pass-through options): tol = 1e-8,
// max_iter = 3000, mumps_mem_percent = 100, mumps_pivot_order = 0 (AMD), print_level = 0,
// mu_strategy = adaptive (exact Hessian only), sb = yes; with a primal-dual warm start also
// warm_start_ipopt_defaults().
#pragma once

#include <sens/config.hpp>
#include <sens/ocp/problem.hpp>
#include <sens/ocp/solution.hpp>
#include <sens/ocp/transcription.hpp>
#include <string>
#include <utility>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace ocp {

enum class HessianMode { exact, lbfgs };
[[nodiscard]] HessianMode parse_hessian_mode(std::string_view s);  // "exact" | "lbfgs"
[[nodiscard]] const char* to_string(HessianMode h) noexcept;

struct SolveOptions {
  JacobianScheme jacobian = JacobianScheme::dual;
  HessianMode hessian = HessianMode::exact;
  bool automatic_scaling = true;
  // IPOPT options KEY=VALUE, applied after the defaults above. Integer- and number-valued keys
  // are recognised by parsing the value; anything else is passed as a string.
  std::vector<std::pair<std::string, std::string>> ipopt;
  // A previous solution (any node count) to start from: states and controls are interpolated to
  // the new nodes and tf is copied (the paper's 100 -> 200 -> 300 nodes procedure).
  const OcpSolution* warm_start = nullptr;
  // With a warm start from a converged solution whose multipliers are known (OcpSolution::
  // converged and has_multipliers): interpolate the multipliers too (costates, path and bound
  // multipliers, normalised by the quadrature weights; docs/ocp.md, "Warm start") and start IPOPT
  // from that primal-dual point (warm_start_init_point = yes, see warm_start_ipopt_defaults).
  // false: the primal point only.
  bool warm_start_multipliers = true;
  // The most memory solve() may plan to use (estimated_memory_bytes); 0: the machine's physical
  // memory.
  double memory_limit_bytes = 0.0;
};

// The memory a solve on `nodes` collocation points needs, estimated before anything is allocated
// (docs/ocp.md, "Memory"): the Jacobian and Hessian triplets, held three times (the transcription,
// IPOPT, MUMPS), plus the LU factors of the KKT matrix, whose state block fills in because the
// differentiation matrix couples every node: 48 bytes per (state_dim * nodes)^2, measured.
[[nodiscard]] double estimated_memory_bytes(const OcpProblem& problem, int nodes);
[[nodiscard]] double physical_memory_bytes();  // 0 when unknown
// Throws Error(invalid_input) naming both numbers when the estimate exceeds the limit
// (SolveOptions::memory_limit_bytes, else the physical memory); solve() calls it first.
void check_memory(const OcpProblem& problem, int nodes, const SolveOptions& options);

// The IPOPT options a primal-dual warm start sets (before SolveOptions::ipopt, which may override
// them), as KEY=VALUE pairs.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> warm_start_ipopt_defaults();

// Solves the problem on `nodes` collocation points. Never throws for a solve that does not
// converge: the returned solution says so in `status` / `converged`. Throws Error(invalid_input)
// for a bad problem, a node count whose memory estimate exceeds the limit (check_memory), or an
// IPOPT option that is unknown or of the wrong type or range.
[[nodiscard]] OcpSolution solve(const OcpProblem& problem, int nodes, const SolveOptions& options = {});

// The NLP starting point interpolated from a previous solution.
[[nodiscard]] std::vector<double> warm_start_point(const Transcription& tr, const OcpSolution& coarse);

// A primal-dual starting point interpolated from a previous solution (docs/ocp.md, "Warm start"):
// the primal point of warm_start_point and, when the coarse solution has them and `multipliers`
// is set, IPOPT's multipliers for the new transcription (lambda: constraints F then G; z_lo, z_hi:
// variable bounds); these are empty otherwise.
struct WarmStartIterate {
  std::vector<double> z, z_lo, z_hi, lambda;
  [[nodiscard]] bool has_multipliers() const { return !lambda.empty(); }
};
[[nodiscard]] WarmStartIterate warm_start_iterate(const Transcription& tr, const OcpSolution& coarse,
                                                  bool multipliers = true);

// glibc only (a no-op elsewhere): serve large blocks from the heap and keep freed memory in the
// process instead of returning it to the kernel. MUMPS allocates its factorisation workspace
// afresh at every factorisation; with glibc's defaults each block of more than 32 MiB is a new
// mmap, so the kernel page-faults and zeroes it every time (a quarter of the CPU time of the
// 300-node shuttle). Process-wide and irreversible, so it is not done by solve(): call it once
// from a program that mainly solves (the CLI and bench/ocp do).
void retain_freed_memory();

}  // namespace ocp
SENS_END_NAMESPACE
