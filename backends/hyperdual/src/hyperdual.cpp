#include <sens/backend_support.hpp>
#include <sens/backends/hyperdual.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends {

std::string_view HyperDualBackend::description() const {
  return "hyper-dual numbers through the whole propagation (exact STM and STT in one pass, or per index pair)";
}

std::vector<OptionSpec> HyperDualBackend::options() const {
  return {{"mode", "vector",
           "vector: one propagation in HyperDual<n+m> gives the whole tensor; "
           "pairs: the paper's four-part hyper-dual number, one propagation per (j,k), j <= k"}};
}

namespace {

Result propagate_vector(std::string_view name, const Dynamics& d, const Problem& p) {
  Result r = make_result(d, p);
  const int n = r.n, m = r.m, w = n + m;
  dispatch_width(w, [&](auto width) {
    constexpr int W = decltype(width)::value;
    std::vector<HyperDual<W>> x(n), u(m);
    for (int i = 0; i < n; ++i) x[i] = HyperDual<W>::variable(p.x0[i], i);
    for (int j = 0; j < m; ++j) u[j] = HyperDual<W>::variable(p.u[j], n + j);
    auto f = [&d, &u](double t, const HyperDual<W>* xs, HyperDual<W>* dx) { d.rhs(t, xs, u.data(), dx); };
    const auto stats = integrate_adaptive<HyperDual<W>>(f, n, n, p, x.data(), r);
    require_success(name, stats, p);
    add_stats(r, stats);
    r.xf.resize(n);
    r.stm.resize(static_cast<std::size_t>(n) * n);
    r.dxf_du.resize(static_cast<std::size_t>(n) * m);
    if (p.order == 2) r.stt.resize(static_cast<std::size_t>(n) * n * n);
    for (int i = 0; i < n; ++i) {
      r.xf[i] = x[i].v;
      for (int j = 0; j < n; ++j) r.stm[i * n + j] = x[i].g[j];
      for (int j = n; j < W; ++j) r.dxf_du[i * m + j - n] = x[i].g[j];
      if (p.order == 2)
        for (int j = 0; j < n; ++j)
          for (int k = 0; k < n; ++k) r.stt[(i * n + j) * n + k] = x[i].hess(j, k);
    }
  });
  return r;
}

// One four-part hyper-dual propagation with eps1 on component j and eps2 on component k of
// z = (x0, u) (j == k allowed).
std::vector<HyperPair> propagate_pair(std::string_view name, const Dynamics& d, const Problem& p, int j, int k,
                                      Result& r) {
  const int n = d.state_dim(), m = d.control_dim();
  std::vector<HyperPair> x(n), u(m);
  for (int i = 0; i < n + m; ++i) {
    const double v = i < n ? p.x0[i] : p.u[i - n];
    (i < n ? x[i] : u[i - n]) = HyperPair::variable(v, i == j, i == k);
  }
  auto f = [&d, &u](double t, const HyperPair* xs, HyperPair* dx) { d.rhs(t, xs, u.data(), dx); };
  Problem q = p;
  q.record_mesh = p.record_mesh && r.mesh_t.empty();
  const auto stats = integrate_adaptive<HyperPair>(f, n, n, q, x.data(), r);
  require_success(name, stats, p);
  add_stats(r, stats);
  return x;
}

Result propagate_pairs(std::string_view name, const Dynamics& d, const Problem& p) {
  Result r = make_result(d, p);
  const int n = r.n, m = r.m;
  r.stm.assign(static_cast<std::size_t>(n) * n, 0.0);
  r.dxf_du.assign(static_cast<std::size_t>(n) * m, 0.0);
  if (p.order == 2) r.stt.assign(static_cast<std::size_t>(n) * n * n, 0.0);
  // Diagonal runs give the STM columns (and the STT's diagonal); off-diagonal runs only the STT.
  for (int j = 0; j < n; ++j) {
    for (int k = j; k < (p.order == 2 ? n : j + 1); ++k) {
      const auto x = propagate_pair(name, d, p, j, k, r);
      if (r.xf.empty()) {
        r.xf.resize(n);
        for (int i = 0; i < n; ++i) r.xf[i] = x[i].v;
      }
      for (int i = 0; i < n; ++i) {
        if (j == k) r.stm[i * n + j] = x[i].e1;
        if (p.order == 2) {
          r.stt[(i * n + j) * n + k] = x[i].e12;
          r.stt[(i * n + k) * n + j] = x[i].e12;
        }
      }
    }
  }
  for (int c = 0; c < m; ++c) {
    const auto x = propagate_pair(name, d, p, n + c, n + c, r);
    for (int i = 0; i < n; ++i) r.dxf_du[i * m + c] = x[i].e1;
  }
  return r;
}

}  // namespace

Result HyperDualBackend::propagate(const Dynamics& d, const Problem& p) const {
  const OptionValues opts(name(), options(), p.options);
  if (opts.choice("mode", {"vector", "pairs"}) == "pairs") return propagate_pairs(name(), d, p);
  return propagate_vector(name(), d, p);
}

}  // namespace backends
SENS_END_NAMESPACE
