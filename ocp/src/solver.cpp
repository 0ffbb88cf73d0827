// sens ocp: the IPOPT solve of a transcribed problem (ocp/solver.hpp): the TNLP adapter, IPOPT's
// options and statuses, the memory check and the solve itself (the warm start is in
// warm_start.cpp).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <time.h>
#include <unistd.h>

#include <IpIpoptApplication.hpp>
#include <IpRegOptions.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <sens/ocp/solver.hpp>
#include <string>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <sens/error.hpp>
#include <sens/parse.hpp>

SENS_BEGIN_NAMESPACE
namespace ocp {

HessianMode parse_hessian_mode(std::string_view s) {
  if (s == "exact") return HessianMode::exact;
  if (s == "lbfgs") return HessianMode::lbfgs;
  throw Error(ErrorKind::invalid_input, "unknown Hessian mode '" + std::string(s) + "'; accepted: exact, lbfgs");
}

const char* to_string(HessianMode h) noexcept { return h == HessianMode::exact ? "exact" : "lbfgs"; }

namespace {

using Ipopt::Index;
using Ipopt::Number;

double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

const char* status_words(Ipopt::SolverReturn s) {
  switch (s) {
    case Ipopt::SUCCESS:
      return "optimal solution found";
    case Ipopt::MAXITER_EXCEEDED:
      return "maximum number of iterations exceeded";
    case Ipopt::CPUTIME_EXCEEDED:
      return "maximum CPU time exceeded";
    case Ipopt::STOP_AT_TINY_STEP:
      return "search direction becomes too small";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT:
      return "solved to acceptable level";
    case Ipopt::LOCAL_INFEASIBILITY:
      return "converged to a point of local infeasibility";
    case Ipopt::USER_REQUESTED_STOP:
      return "stopped by the user";
    case Ipopt::FEASIBLE_POINT_FOUND:
      return "feasible point found";
    case Ipopt::DIVERGING_ITERATES:
      return "iterates diverging";
    case Ipopt::RESTORATION_FAILURE:
      return "restoration phase failed";
    case Ipopt::ERROR_IN_STEP_COMPUTATION:
      return "error in step computation";
    case Ipopt::INVALID_NUMBER_DETECTED:
      return "invalid number in NLP function or derivative detected";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM:
      return "problem has too few degrees of freedom";
    case Ipopt::INVALID_OPTION:
      return "invalid option";
    case Ipopt::OUT_OF_MEMORY:
      return "not enough memory";
    case Ipopt::INTERNAL_ERROR:
      return "internal error";
    case Ipopt::UNASSIGNED:
      return "unassigned";
  }
  return "unknown";
}

bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

class OcpTnlp final : public Ipopt::TNLP {
 public:
  OcpTnlp(const Transcription& tr, WarmStartIterate start, bool exact_hessian, bool scale)
      : m_tr(tr),
        m_start(std::move(start.z)),
        m_start_zl(std::move(start.z_lo)),
        m_start_zu(std::move(start.z_hi)),
        m_start_lambda(std::move(start.lambda)),
        m_exact(exact_hessian),
        m_scale(scale) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = m_tr.num_variables();
    m = m_tr.num_constraints();
    nnz_jac_g = static_cast<Index>(m_tr.jacobian_rows().size());
    nnz_h_lag = m_exact ? static_cast<Index>(m_tr.hessian_rows().size()) : 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    m_tr.bounds(x_l, x_u, g_l, g_u);
    for (Index k = 0; k < m_tr.num_variables(); ++k) {
      if (!std::isfinite(x_l[k])) x_l[k] = -1e20;
      if (!std::isfinite(x_u[k])) x_u[k] = 1e20;
    }
    for (Index k = 0; k < m_tr.num_constraints(); ++k) {
      if (!std::isfinite(g_l[k])) g_l[k] = -1e20;
      if (!std::isfinite(g_u[k])) g_u[k] = 1e20;
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_z && m_start_zl.size() != static_cast<std::size_t>(n)) return false;
    if (init_lambda && m_start_lambda.size() != static_cast<std::size_t>(m)) return false;
    if (init_x) std::copy(m_start.begin(), m_start.begin() + n, x);
    if (init_z) {
      std::copy(m_start_zl.begin(), m_start_zl.end(), z_l);
      std::copy(m_start_zu.begin(), m_start_zu.end(), z_u);
    }
    if (init_lambda) std::copy(m_start_lambda.begin(), m_start_lambda.end(), lambda);
    return true;
  }
  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index n, Number* x_scaling, bool& use_g_scaling,
                              Index m, Number* g_scaling) override {
    if (!m_scale) {
      obj_scaling = 1.0;
      use_x_scaling = use_g_scaling = false;
      return true;
    }
    const NlpScaling sc = m_tr.automatic_scaling(m_start.data());
    obj_scaling = sc.objective;
    use_x_scaling = use_g_scaling = true;
    std::copy(sc.variables.begin(), sc.variables.begin() + n, x_scaling);
    std::copy(sc.constraints.begin(), sc.constraints.begin() + m, g_scaling);
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    obj = m_tr.objective(x);
    return std::isfinite(obj);
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    m_tr.objective_gradient(x, grad);
    return all_finite(grad, n);
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    m_tr.constraints(x, g);
    return all_finite(g, m);
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* row, Index* col, Number* values) override {
    if (values == nullptr) {
      std::copy(m_tr.jacobian_rows().begin(), m_tr.jacobian_rows().end(), row);
      std::copy(m_tr.jacobian_cols().begin(), m_tr.jacobian_cols().end(), col);
      return true;
    }
    m_tr.jacobian_values(x, values);
    return all_finite(values, nele);
  }
  bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number* lambda, bool, Index nele, Index* row,
              Index* col, Number* values) override {
    if (!m_exact) return false;
    if (values == nullptr) {
      std::copy(m_tr.hessian_rows().begin(), m_tr.hessian_rows().end(), row);
      std::copy(m_tr.hessian_cols().begin(), m_tr.hessian_cols().end(), col);
      return true;
    }
    m_tr.hessian_values(x, sigma, lambda, values);
    return all_finite(values, nele);
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number, Number, Number, Number,
                             Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    m_iterations = iter;
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_l, const Number* z_u,
                         Index m, const Number*, const Number* lambda, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    m_status = status;
    m_x.assign(x, x + n);
    m_zl.assign(z_l, z_l + n);
    m_zu.assign(z_u, z_u + n);
    m_lambda.assign(lambda, lambda + m);
    m_obj = obj;
    m_finalized = true;
  }

  const Transcription& m_tr;
  std::vector<double> m_start, m_start_zl, m_start_zu, m_start_lambda;
  bool m_exact, m_scale;
  Index m_iterations = 0;
  Ipopt::SolverReturn m_status = Ipopt::UNASSIGNED;
  std::vector<double> m_x, m_zl, m_zu, m_lambda;
  double m_obj = 0.0;
  bool m_finalized = false;
};

// "in [0, inf)", "in (0, 1]", ... for a number or integer option.
std::string range_words(const Ipopt::RegisteredOption& reg, bool integer) {
  auto num = [&](double v) { return integer ? std::to_string(static_cast<long>(v)) : fmt::format("{}", v); };
  const bool lo = reg.HasLower(), hi = reg.HasUpper();
  const bool lo_closed = lo && (integer || !reg.LowerStrict());
  const bool hi_closed = hi && (integer || !reg.UpperStrict());
  return fmt::format("in {}{}, {}{}", lo_closed ? "[" : "(",
                     lo ? num(integer ? reg.LowerInteger() : reg.LowerNumber()) : "-inf",
                     hi ? num(integer ? reg.UpperInteger() : reg.UpperNumber()) : "inf", hi_closed ? "]" : ")");
}

// Sets one pass-through option with the type IPOPT registered for it. The value is checked
// against the registered type and range first: IPOPT itself answers a bad value by printing the
// option's documentation on standard output.
void set_option(Ipopt::IpoptApplication& app, const std::string& key, const std::string& value) {
  const Ipopt::SmartPtr<const Ipopt::RegisteredOption> reg = app.RegOptions()->GetOption(key);
  if (!Ipopt::IsValid(reg)) {
    throw Error(ErrorKind::invalid_input, "IPOPT has no option '" + key + "' (see IPOPT's options reference)");
  }
  Ipopt::OptionsList& opts = *app.Options();
  std::string expected;
  bool valid = false;
  switch (reg->Type()) {
    case Ipopt::OT_Integer: {
      // The library's rule for integers (sens/parse.hpp), then IPOPT's range.
      expected = "an integer " + range_words(*reg, true);
      try {
        const long iv = parse_integer(value, "IPOPT option " + key, std::numeric_limits<Index>::min(),
                                      std::numeric_limits<Index>::max());
        valid = reg->IsValidIntegerSetting(static_cast<Index>(iv)) && opts.SetIntegerValue(key, static_cast<Index>(iv));
      } catch (const Error&) {
        valid = false;
      }
      break;
    }
    case Ipopt::OT_Number: {
      expected = "a number " + range_words(*reg, false);
      try {
        const double dv = parse_real(value, "IPOPT option " + key);
        valid = reg->IsValidNumberSetting(dv) && opts.SetNumericValue(key, dv);
      } catch (const Error&) {
        valid = false;
      }
      break;
    }
    default: {
      valid = reg->IsValidStringSetting(value);
      std::vector<std::string> accepted;
      for (const auto& s : reg->GetValidStrings()) accepted.push_back(s.value_);
      expected = accepted.size() == 1 && accepted[0] == "*" ? std::string("a string")
                                                            : fmt::format("one of {}", fmt::join(accepted, ", "));
      if (valid) valid = opts.SetStringValue(key, value);
      break;
    }
  }
  if (!valid) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("IPOPT option {}: expected {}, but '{}' was given (see IPOPT's options reference)", key,
                            expected, value));
  }
}

}  // namespace

std::vector<std::pair<std::string, std::string>> warm_start_ipopt_defaults() {
  // The interpolated point is close to the optimum and its multipliers are consistent with it, so
  // IPOPT should move it into the interior only a little. IPOPT's warm-start pushes (1e-3 of the
  // scaled distance to each bound, and multipliers >= 1e-3) undo much of it: shuttle, 300 nodes
  // from 100, 19 iterations with 1e-3, 13 with 1e-4, 7 with 1e-5, 7 with 3e-6, 8 with 1e-6, 11
  // with 1e-7 (docs/ocp.md, "Warm start"). mu_init only matters for the monotone barrier strategy
  // (the quasi-Newton default); with the exact Hessian's adaptive strategy the barrier parameter
  // follows the start's complementarity.
  return {{"warm_start_init_point", "yes"},
          {"warm_start_bound_push", "1e-5"},
          {"warm_start_slack_bound_push", "1e-5"},
          {"warm_start_mult_bound_push", "1e-5"},
          {"mu_init", "1e-6"}};
}

void retain_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);              // no mmap'ed blocks: everything from the heap
  mallopt(M_TRIM_THRESHOLD, 1 << 30);  // keep up to 1 GiB of freed heap top instead of trimming
  mallopt(M_TOP_PAD, 64 << 20);        // grow the heap in 64 MiB steps
#endif
}

double estimated_memory_bytes(const OcpProblem& problem, int nodes) {
  const double n = nodes;
  const double ns = problem.dynamics ? problem.dynamics->state_dim() : 0;
  const double nc = problem.dynamics ? problem.dynamics->control_dim() : 0;
  const double ng = static_cast<double>(problem.path.size());
  const double w = ns + nc;
  // Triplets (8-byte value, two 4-byte indices), held by the transcription, by IPOPT and by MUMPS.
  const double jacobian = n * (n + 1) * ns + n * (ns + ng) * (w + 1);
  const double hessian = n * (w * (w + 1) / 2 + w) + 1;
  const double triplets = 3.0 * 16.0 * (jacobian + hessian);
  // The LU factors of the KKT matrix: D~ couples every node, so the state block fills in; measured
  // at 42-48 bytes per (ns n)^2 from 100 to 400 nodes on both problems (peak resident memory).
  const double factor = 48.0 * (ns * n) * (ns * n);
  return triplets + factor;
}

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

void check_memory(const OcpProblem& problem, int nodes, const SolveOptions& options) {
  const double limit = options.memory_limit_bytes > 0 ? options.memory_limit_bytes : physical_memory_bytes();
  const double need = estimated_memory_bytes(problem, nodes);
  if (limit > 0 && need > limit) {
    auto gib = [](double bytes) { return fmt::format("{:.3g} GiB", bytes / (1024.0 * 1024.0 * 1024.0)); };
    throw Error(ErrorKind::invalid_input,
                fmt::format("'{}' on {} nodes would need about {} of memory for the transcription and IPOPT "
                            "(docs/ocp.md, \"Memory\"), more than the limit of {} ({}); use fewer nodes",
                            problem.name, nodes, gib(need), gib(limit),
                            options.memory_limit_bytes > 0 ? "SolveOptions::memory_limit_bytes"
                                                           : "this machine's physical memory"));
  }
}

OcpSolution solve(const OcpProblem& problem, int nodes, const SolveOptions& options) {
  check_memory(problem, nodes, options);
  Transcription tr(problem, nodes, options.jacobian);
  WarmStartIterate start;
  if (options.warm_start) {
    // The multipliers of a solve that stopped early (e.g. at a CPU cap) are not an optimum's.
    const OcpSolution& coarse = *options.warm_start;
    start = warm_start_iterate(tr, coarse, options.warm_start_multipliers && coarse.converged);
  } else {
    start.z = tr.cold_start();
  }
  const bool exact = options.hessian == HessianMode::exact;

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& opts = *app->Options();
  opts.SetStringValue("sb", "yes");
  opts.SetIntegerValue("print_level", 0);
  opts.SetNumericValue("tol", 1e-8);
  opts.SetIntegerValue("max_iter", 3000);
  // MUMPS' workspace: IPOPT's default over-allocates by 1000 % and clears it at every
  // factorisation, which costs more than the factorisation itself here; IPOPT grows it on demand.
  opts.SetIntegerValue("mumps_mem_percent", 100);
  // Approximate minimum degree ordering: on these KKT matrices (dense fronts from D~) it gave the
  // cheapest factorisations (shuttle, 100 nodes: 5.2 s instead of 8.1 s with MUMPS' automatic
  // choice, reference BLAS). At 300 nodes (OpenBLAS, primal-dual warm start, 7 iterations) AMD,
  // AMF, METIS and the automatic choice were within the run-to-run noise (3.0-3.7 s each);
  // IPOPT's default mumps_permuting_scaling = 7 matters far more (0: 14.6 s instead of 3.6 s).
  opts.SetIntegerValue("mumps_pivot_order", 0);
  opts.SetStringValue("hessian_approximation", exact ? "exact" : "limited-memory");
  if (exact) opts.SetStringValue("mu_strategy", "adaptive");
  if (options.automatic_scaling) opts.SetStringValue("nlp_scaling_method", "user-scaling");
  if (start.has_multipliers())
    for (const auto& [k, v] : warm_start_ipopt_defaults()) set_option(*app, k, v);
  for (const auto& [k, v] : options.ipopt) set_option(*app, k, v);

  const double cpu0 = cpu_now();
  const auto wall0 = std::chrono::steady_clock::now();
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    throw Error(ErrorKind::invalid_input, "IPOPT could not be initialised (check the --ipopt options)");
  }
  Ipopt::SmartPtr<OcpTnlp> nlp = new OcpTnlp(tr, std::move(start), exact, options.automatic_scaling);
  const Ipopt::ApplicationReturnStatus rs = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
  const double cpu = cpu_now() - cpu0;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  OcpSolution sol;
  sol.problem = problem.name;
  sol.nodes = nodes;
  sol.state_dim = tr.state_dim();
  sol.control_dim = tr.control_dim();
  sol.jacobian = to_string(options.jacobian);
  sol.hessian = to_string(options.hessian);
  sol.cpu_seconds = cpu;
  sol.wall_seconds = wall;
  sol.iterations = static_cast<int>(nlp->m_iterations);
  if (Ipopt::IsValid(app->Statistics())) sol.iterations = static_cast<int>(app->Statistics()->IterationCount());
  if (!nlp->m_finalized) {
    sol.status = "IPOPT stopped before a solution (application status " + std::to_string(static_cast<int>(rs)) + ")";
    return sol;
  }
  sol.status = status_words(nlp->m_status);
  sol.converged = nlp->m_status == Ipopt::SUCCESS || nlp->m_status == Ipopt::STOP_AT_ACCEPTABLE_POINT;

  const int n = nodes, ns = sol.state_dim, nc = sol.control_dim;
  const double* z = nlp->m_x.data();
  const double* lam = nlp->m_lambda.data();
  const FlippedRadau& lgr = tr.radau();
  sol.t0 = problem.t0;
  sol.tf = tr.final_time(z);
  sol.tau = lgr.tau;
  sol.t.resize(n + 1);
  for (int i = 0; i <= n; ++i) sol.t[i] = tr.node_time(i, sol.tf);
  sol.states.assign(static_cast<std::size_t>(n + 1) * ns, 0.0);
  sol.controls.assign(static_cast<std::size_t>(n + 1) * nc, 0.0);
  sol.costates.assign(static_cast<std::size_t>(n + 1) * ns, 0.0);
  sol.path_multipliers.assign(static_cast<std::size_t>(n) * tr.path_dim(), 0.0);
  sol.state_bound_lo.assign(static_cast<std::size_t>(n + 1) * ns, 0.0);
  sol.state_bound_hi.assign(static_cast<std::size_t>(n + 1) * ns, 0.0);
  sol.control_bound_lo.assign(static_cast<std::size_t>(n + 1) * nc, 0.0);
  sol.control_bound_hi.assign(static_cast<std::size_t>(n + 1) * nc, 0.0);
  const double* zl = nlp->m_zl.data();
  const double* zu = nlp->m_zu.data();
  if (tr.index_tf() >= 0) {
    sol.tf_bound_lo = zl[tr.index_tf()];
    sol.tf_bound_hi = zu[tr.index_tf()];
  }
  for (int i = 0; i <= n; ++i) {
    for (int s = 0; s < ns; ++s) {
      sol.states[i * ns + s] = z[tr.index_x(i, s)];
      sol.state_bound_lo[i * ns + s] = zl[tr.index_x(i, s)];
      sol.state_bound_hi[i * ns + s] = zu[tr.index_x(i, s)];
    }
    if (i > 0) {
      for (int c = 0; c < nc; ++c) {
        sol.controls[i * nc + c] = z[tr.index_u(i, c)];
        sol.control_bound_lo[i * nc + c] = zl[tr.index_u(i, c)];
        sol.control_bound_hi[i * nc + c] = zu[tr.index_u(i, c)];
      }
      for (int s = 0; s < ns; ++s) sol.costates[i * ns + s] = -lam[tr.row_f(i, s)] / lgr.weights[i - 1];
      for (int g = 0; g < tr.path_dim(); ++g) sol.path_multipliers[(i - 1) * tr.path_dim() + g] = lam[tr.row_g(i, g)];
    }
  }
  // Row 0 of controls and costates: the collocation interpolants extrapolated to tau = -1.
  {
    BarycentricInterpolant at_collocation(std::vector<double>(lgr.tau.begin() + 1, lgr.tau.end()));
    std::vector<double> buf(static_cast<std::size_t>(n) * std::max(ns, nc));
    if (nc > 0) {
      std::copy(sol.controls.begin() + nc, sol.controls.end(), buf.begin());
      at_collocation.evaluate(-1.0, buf, nc, nc, sol.controls.data());
    }
    std::copy(sol.costates.begin() + ns, sol.costates.end(), buf.begin());
    at_collocation.evaluate(-1.0, buf, ns, ns, sol.costates.data());
  }
  sol.cost = tr.objective(z);
  sol.objective = problem.report ? problem.report(z + tr.index_x(n, 0), sol.tf) : sol.cost;
  sol.build_interpolants();
  return sol;
}

}  // namespace ocp
SENS_END_NAMESPACE
