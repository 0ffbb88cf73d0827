#include <sens/backend_support.hpp>
#include <sens/backends/dual.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends {

std::string_view DualBackend::description() const {
  return "forward-mode dual numbers through the whole propagation (exact STM and dxf/du)";
}

Result DualBackend::propagate(const Dynamics& d, const Problem& p) const {
  (void)OptionValues(name(), options(), p.options);  // refuses unknown options
  Result r = make_result(d, p);
  const int n = r.n, m = r.m, w = n + m;
  dispatch_width(w, [&](auto width) {
    constexpr int W = decltype(width)::value;
    std::vector<Dual<W>> x(n), u(m);
    for (int i = 0; i < n; ++i) x[i] = Dual<W>::variable(p.x0[i], i);
    for (int j = 0; j < m; ++j) u[j] = Dual<W>::variable(p.u[j], n + j);
    auto f = [&d, &u](double t, const Dual<W>* xs, Dual<W>* dx) { d.rhs(t, xs, u.data(), dx); };
    const auto stats = integrate_adaptive<Dual<W>>(f, n, n, p, x.data(), r);
    require_success(name(), stats, p);
    add_stats(r, stats);
    r.xf.resize(n);
    r.stm.resize(static_cast<std::size_t>(n) * n);
    r.dxf_du.resize(static_cast<std::size_t>(n) * m);
    for (int i = 0; i < n; ++i) {
      r.xf[i] = x[i].v;
      for (int j = 0; j < n; ++j) r.stm[i * n + j] = x[i].d[j];
      for (int j = n; j < W; ++j) r.dxf_du[i * m + j - n] = x[i].d[j];
    }
  });
  return r;
}

}  // namespace backends
SENS_END_NAMESPACE
