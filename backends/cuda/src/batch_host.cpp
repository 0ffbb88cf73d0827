// sens backend `cuda`: the host side of the GPU batch (sens/backends/cuda_batch.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <sens/backend_support.hpp>
#include <sens/backends/cuda_batch.hpp>
#include <sens/diff/seeds.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens/scalar_family.hpp>
#include <stdexcept>
#include <vector>

#include "batch_kernel.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda::batch {

std::string ineligible(const Dynamics& d, std::span<const Problem> rows) {
  const int n = d.state_dim(), w = n + d.control_dim();
  if (rows.empty()) return "no rows";
  if (w < 1 || w > SENS_MAX_WIDTH)
    return fmt::format("the model's state plus control dimension {} is outside [1, {}]", w, SENS_MAX_WIDTH);
  if (d.device_source().empty() || d.device_type_name().empty()) return "the model ships no device source";
  const Problem& first = rows.front();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Problem& p = rows[i];
    if (p.order != 1 && p.order != 2)
      return fmt::format("row {} asks for order {} (the GPU batch does 1 and 2)", i, p.order);
    if (p.order != first.order) return fmt::format("row {} asks for order {}, row 0 for {}", i, p.order, first.order);
    if (!p.times.empty()) return fmt::format("row {} asks for outputs along the way (times)", i);
    if (!p.wrt.empty()) return fmt::format("row {} asks for parameter derivatives (wrt)", i);
    if (p.record_mesh) return fmt::format("row {} asks for the mesh (record_mesh)", i);
    if (p.options != first.options) return fmt::format("row {} has other backend options than row 0", i);
    if (p.integrator.method != first.integrator.method)
      return fmt::format("row {} asks for method {}, row 0 for {}", i, to_string(p.integrator.method),
                         to_string(first.integrator.method));
    if (p.params.size() != d.parameter_specs().size()) return fmt::format("row {}'s parameters are not resolved", i);
    try {
      check_integration(n, n, p.t0, p.tf, p.integrator);
    } catch (const Error& e) {
      return fmt::format("row {}: {}", i, e.what());
    }
  }
  return {};
}

int row_doubles(const Dynamics& d) {
  return d.state_dim() + d.control_dim() + static_cast<int>(d.parameter_specs().size()) + 2;
}

int out_doubles(const Dynamics& d, int order) {
  return d.state_dim() * cuda_kernels::batch_parts(d.state_dim() + d.control_dim(), order);
}

std::size_t bytes_per_row(const Dynamics& d, int order) {
  return static_cast<std::size_t>(row_doubles(d) + out_doubles(d, order)) * sizeof(double) + sizeof(IntegratorOptions) +
         sizeof(IntegrationStats);
}

long long chunk_rows(long long total, long long resident_threads, std::size_t bytes_per_row, std::size_t budget,
                     long long asked) {
  long long rows = asked > 0 ? asked : 16 * std::max(1LL, resident_threads);
  const long long fit = static_cast<long long>(budget / std::max<std::size_t>(1, bytes_per_row));
  rows = std::min(rows, std::max(1LL, fit));
  return std::max(1LL, std::min(rows, std::max(1LL, total)));
}

std::vector<Chunk> chunks(long long total, long long per_chunk) {
  std::vector<Chunk> out;
  per_chunk = std::max(1LL, per_chunk);
  for (long long first = 0; first < total; first += per_chunk)
    out.push_back({first, std::min(per_chunk, total - first)});
  return out;
}

void pack_rows(const Dynamics& d, std::span<const Problem> rows, std::size_t first, std::size_t count, double* out_rows,
               IntegratorOptions* out_options) {
  const int rd = row_doubles(d);
  for (std::size_t k = 0; k < count; ++k) {
    const Problem& p = rows[first + k];
    double* r = out_rows + k * static_cast<std::size_t>(rd);
    std::copy(p.x0.begin(), p.x0.end(), r);
    std::copy(p.u.begin(), p.u.end(), r + p.x0.size());
    std::copy(p.params.begin(), p.params.end(), r + p.x0.size() + p.u.size());
    r[rd - 2] = p.t0;
    r[rd - 1] = p.tf;
    out_options[k] = p.integrator;
  }
}

Result assemble(const Dynamics& d, const Problem& p, const double* flat, const IntegrationStats& st) {
  Result r = make_result(d, p);
  const int n = r.n, w = r.n + r.m;
  const diff::Seeds seeds = diff::Seeds::all(w);
  std::vector<double> jac(static_cast<std::size_t>(n) * w);
  r.xf.resize(static_cast<std::size_t>(n));
  dispatch_width(w, [&](auto width) {
    constexpr int W = decltype(width)::value;
    if (p.order == 1) {  // as `dual`: diff::dual_jacobian
      std::vector<Dual<W>> y(static_cast<std::size_t>(n));
      std::memcpy(static_cast<void*>(y.data()), flat, y.size() * sizeof(Dual<W>));
      diff::scatter_first(seeds, static_cast<const Dual<W>*>(y.data()), n, jac.data(), w);
      for (int i = 0; i < n; ++i) r.xf[i] = y[i].v;
      store_jacobian(r, jac);
    } else {  // as `hyperdual` mode=vector: diff::hyperdual_hessian over all w inputs
      std::vector<HyperDual<W>> y(static_cast<std::size_t>(n));
      std::memcpy(static_cast<void*>(y.data()), flat, y.size() * sizeof(HyperDual<W>));
      std::vector<double> hess(static_cast<std::size_t>(n) * w * w);
      diff::scatter_first(seeds, static_cast<const HyperDual<W>*>(y.data()), n, jac.data(), w);
      diff::scatter_second(seeds, static_cast<const HyperDual<W>*>(y.data()), n, hess.data(), w);
      for (int i = 0; i < n; ++i) r.xf[i] = y[i].v;
      store_jacobian(r, jac);
      store_hessian(r, hess, w);
    }
  });
  r.steps = st.steps;
  r.rejected_steps = st.rejected_steps;
  r.rhs_evaluations = st.rhs_evaluations;
  r.status = st.status;
  if (st.status == IntegrationStatus::success) {
    r.t_end = p.tf;
  } else {
    r.t_end = st.t_end;
    r.message = "cuda: " + describe_failure(st, p.t0, p.tf);
  }
  return r;
}

}  // namespace backends::cuda::batch
SENS_END_NAMESPACE
