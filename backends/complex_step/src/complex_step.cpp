#include <complex>
#include <sens/backend_support.hpp>
#include <sens/backends/complex_step.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends {

std::string_view ComplexStepBackend::description() const {
  return "complex-step derivatives, one std::complex<double> propagation per component (first order)";
}

std::vector<OptionSpec> ComplexStepBackend::options() const {
  return {{"step", "1e-30", "imaginary perturbation h (relative to max(|z_j|, 1))"}};
}

Result ComplexStepBackend::propagate(const Dynamics& d, const Problem& p) const {
  using C = std::complex<double>;
  const OptionValues opts(name(), options(), p.options);
  const double step = opts.real("step", 1e-300, 1e-2);
  Result r = make_result(d, p);
  const int n = r.n, m = r.m, w = n + m;
  r.stm.resize(static_cast<std::size_t>(n) * n);
  r.dxf_du.resize(static_cast<std::size_t>(n) * m);
  std::vector<C> x(n), u(m);
  for (int j = 0; j < w; ++j) {
    const double zj = j < n ? p.x0[j] : p.u[j - n];
    const double h = step * std::max(std::abs(zj), 1.0);
    for (int i = 0; i < n; ++i) x[i] = C(p.x0[i], i == j ? h : 0.0);
    for (int c = 0; c < m; ++c) u[c] = C(p.u[c], n + c == j ? h : 0.0);
    auto f = [&d, &u](double t, const C* xs, C* dx) { d.rhs(t, xs, u.data(), dx); };
    Problem q = p;
    q.record_mesh = p.record_mesh && j == 0;
    const auto stats = integrate_adaptive<C>(f, n, n, q, x.data(), r);
    require_success(name(), stats, p);
    add_stats(r, stats);
    if (j == 0) {
      r.xf.resize(n);
      for (int i = 0; i < n; ++i) r.xf[i] = x[i].real();
    }
    for (int i = 0; i < n; ++i) {
      if (j < n) {
        r.stm[i * n + j] = x[i].imag() / h;
      } else {
        r.dxf_du[i * m + (j - n)] = x[i].imag() / h;
      }
    }
  }
  return r;
}

}  // namespace backends
SENS_END_NAMESPACE
