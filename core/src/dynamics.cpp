#include <sens/dynamics.hpp>
#include <string>

SENS_BEGIN_NAMESPACE

Dynamics::~Dynamics() = default;

RhsDerivatives rhs_derivatives(const Dynamics& d, double t, std::span<const double> x, std::span<const double> u,
                               int order) {
  const int n = d.state_dim();
  const int m = d.control_dim();
  if (static_cast<int>(x.size()) != n || static_cast<int>(u.size()) != m) {
    throw Error(ErrorKind::invalid_input, "rhs_derivatives: model '" + std::string(d.name()) + "' expects " +
                                              std::to_string(n) + " state and " + std::to_string(m) +
                                              " control values, but " + std::to_string(x.size()) + " and " +
                                              std::to_string(u.size()) + " were given");
  }
  if (order < 0 || order > 2) {
    throw Error(ErrorKind::invalid_input, "rhs_derivatives: order must be in the [0, 2] range, but a value of " +
                                              std::to_string(order) + " was given");
  }
  RhsDerivatives out;
  out.f.assign(n, 0.0);
  if (order == 0) {
    d.rhs(t, x.data(), u.data(), out.f.data());
    return out;
  }
  const int w = n + m;
  out.fx.assign(static_cast<std::size_t>(n) * n, 0.0);
  out.fu.assign(static_cast<std::size_t>(n) * m, 0.0);
  if (order == 1) {
    dispatch_width(w, [&](auto width) {
      constexpr int W = decltype(width)::value;
      Dual<W> z[W];
      for (int j = 0; j < w; ++j) z[j] = Dual<W>::variable(j < n ? x[j] : u[j - n], j);
      Dual<W> f[W];
      d.rhs(t, z, z + n, f);
      for (int i = 0; i < n; ++i) {
        out.f[i] = f[i].v;
        for (int j = 0; j < n; ++j) out.fx[i * n + j] = f[i].d[j];
        for (int j = n; j < W; ++j) out.fu[i * m + j - n] = f[i].d[j];
      }
    });
    return out;
  }
  out.fzz.assign(static_cast<std::size_t>(n) * w * w, 0.0);
  dispatch_width(w, [&](auto width) {
    constexpr int W = decltype(width)::value;
    HyperDual<W> z[W];
    for (int j = 0; j < w; ++j) z[j] = HyperDual<W>::variable(j < n ? x[j] : u[j - n], j);
    HyperDual<W> f[W];
    d.rhs(t, z, z + n, f);
    for (int i = 0; i < n; ++i) {
      out.f[i] = f[i].v;
      for (int j = 0; j < n; ++j) out.fx[i * n + j] = f[i].g[j];
      for (int j = n; j < W; ++j) out.fu[i * m + j - n] = f[i].g[j];
      for (int j = 0; j < w; ++j)
        for (int k = 0; k < w; ++k) out.fzz[(static_cast<std::size_t>(i) * w + j) * w + k] = f[i].hess(j, k);
    }
  });
  return out;
}

SENS_END_NAMESPACE
