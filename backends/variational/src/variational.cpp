#include <sens/backend_support.hpp>
#include <sens/backends/variational.hpp>
#include <sens/error.hpp>
#include <sens/integrator/rk87.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends {

namespace {

constexpr int tri(int w) { return w * (w + 1) / 2; }

// Augmented state layout: y = [x (n) | Phi (n x w, row-major) | Psi (n x w(w+1)/2, each row the
// upper triangle packed as HyperDual::h)], w = n + m.
struct Layout {
  int n, m, w, order;
  [[nodiscard]] int phi() const { return n; }
  [[nodiscard]] int psi() const { return n + n * w; }
  [[nodiscard]] int size() const { return order == 0 ? n : order == 1 ? n + n * w : n + n * w + n * tri(w); }
};

// Order 0: the state alone.
struct StateRhs {
  const Dynamics& d;
  const double* u;
  void operator()(double t, const double* y, double* dy) const { d.rhs(t, y, u, dy); }
};

// Orders 1 and 2, directional. The augmented state is stored component-major: component i is
// the scalar S = Dual<W> (x_i, Phi_i.) or HyperDual<W> (x_i, Phi_i., Psi_i..), so evaluating f
// once at the whole array gives (f, f_x Phi + f_u [0 I], f_x Psi + f_zz[Phi_z, Phi_z]), the
// right-hand sides of seed Eq. 2-3, with no packing. The RK combination is linear with real
// weights, so applying it to these scalars is exactly the RK8(7)13M step of the flat augmented
// ODE.
template <class S>
struct DirectionalRhs {
  const Dynamics& d;
  const S* u;
  void operator()(double t, const S* y, S* dy) const { d.rhs(t, y, u, dy); }
};

template <class S, class Seed>
IntegrationStats run_directional(const Dynamics& d, const Layout& L, const Problem& p, Seed&& seed, std::vector<S>& y,
                                 Result& r) {
  std::vector<S> u(L.m);
  for (int i = 0; i < L.n; ++i) y[i] = seed(p.x0[i], i);  // Phi(t0) = [I 0], Psi(t0) = 0
  for (int j = 0; j < L.m; ++j) u[j] = seed(p.u[j], L.n + j);
  DirectionalRhs<S> rhs{d, u.data()};
  return integrate_adaptive<S>(rhs, L.n, L.n, p, y.data(), r);
}

// Orders 1 and 2, explicit: f_z and f_zz formed by identity seeding, then Eq. 2 and 3 as products
// with the extended map E = [Phi_z; 0 I] (w x w), since dz/dz0 of the constant controls is [0 I].
template <int W>
struct ExplicitRhs {
  static constexpr int T = tri(W);
  const Dynamics& d;
  Layout L;
  const double* u;
  std::vector<double> fz, fzz, E, M;
  ExplicitRhs(const Dynamics& dyn, Layout layout, const double* controls)
      : d(dyn), L(layout), u(controls), fz(L.n * W), fzz(L.n * W * W), E(W * W), M(W * W) {}

  void operator()(double t, const double* y, double* dy) {
    const int n = L.n;
    if (L.order == 1) {
      Dual<W> z[W], f[W];
      for (int j = 0; j < W; ++j) z[j] = Dual<W>::variable(j < n ? y[j] : u[j - n], j);
      d.rhs(t, z, z + n, f);
      for (int i = 0; i < n; ++i) {
        dy[i] = f[i].v;
        for (int j = 0; j < W; ++j) fz[i * W + j] = f[i].d[j];
      }
    } else {
      HyperDual<W> z[W], f[W];
      for (int j = 0; j < W; ++j) z[j] = HyperDual<W>::variable(j < n ? y[j] : u[j - n], j);
      d.rhs(t, z, z + n, f);
      for (int i = 0; i < n; ++i) {
        dy[i] = f[i].v;
        for (int j = 0; j < W; ++j) fz[i * W + j] = f[i].g[j];
        for (int a = 0; a < W; ++a)
          for (int b = 0; b < W; ++b) fzz[(i * W + a) * W + b] = f[i].hess(a, b);
      }
    }
    const double* phi = y + L.phi();
    for (int a = 0; a < W; ++a)
      for (int j = 0; j < W; ++j) E[a * W + j] = a < n ? phi[a * W + j] : (a == j ? 1.0 : 0.0);
    // Eq. 2: dPhi_z/dt = f_z E.
    double* dphi = dy + L.phi();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < W; ++j) {
        double s = 0.0;
        for (int a = 0; a < W; ++a) s += fz[i * W + a] * E[a * W + j];
        dphi[i * W + j] = s;
      }
    if (L.order < 2) return;
    // Eq. 3: dPsi_ijk/dt = sum_l f_x,il Psi_ljk + sum_ab f_zz,iab E_aj E_bk (controls have no Psi).
    const double* psi = y + L.psi();
    double* dpsi = dy + L.psi();
    for (int i = 0; i < n; ++i) {
      const double* H = &fzz[i * W * W];
      for (int a = 0; a < W; ++a)
        for (int k = 0; k < W; ++k) {
          double s = 0.0;
          for (int b = 0; b < W; ++b) s += H[a * W + b] * E[b * W + k];
          M[a * W + k] = s;
        }
      for (int j = 0; j < W; ++j)
        for (int k = j; k < W; ++k) {
          double s = 0.0;
          for (int a = 0; a < W; ++a) s += E[a * W + j] * M[a * W + k];
          for (int l = 0; l < n; ++l) s += fz[i * W + l] * psi[l * T + sym_index(j, k, W)];
          dpsi[i * T + sym_index(j, k, W)] = s;
        }
    }
  }
};

template <class Rhs>
IntegrationStats run(Rhs& rhs, const Layout& L, const Problem& p, std::vector<double>& y, Result& r) {
  return integrate_adaptive<double>(rhs, L.size(), L.n, p, y.data(), r);
}

}  // namespace

std::string_view VariationalBackend::description() const {
  return "state + variational equations (seed Eq. 2-3) integrated together with RK8(7)13M (CPU reference)";
}

std::vector<OptionSpec> VariationalBackend::options() const {
  return {{"rhs", "directional",
           "directional: Eq. 2-3 right-hand sides as one dual/hyper-dual evaluation seeded with (Phi, Psi); "
           "explicit: form f_x, f_xx and contract (slower, independent check)"}};
}

Result VariationalBackend::propagate(const Dynamics& d, const Problem& p) const {
  const OptionValues opts(name(), options(), p.options);
  const bool explicit_rhs = opts.choice("rhs", {"directional", "explicit"}) == "explicit";
  Layout L{d.state_dim(), d.control_dim(), d.state_dim() + d.control_dim(), p.order};
  Result r = make_result(d, p);

  std::vector<double> y(L.size(), 0.0);
  for (int i = 0; i < L.n; ++i) y[i] = p.x0[i];
  if (L.order >= 1)
    for (int i = 0; i < L.n; ++i) y[L.phi() + i * L.w + i] = 1.0;  // Phi(t0) = [I 0]

  IntegrationStats stats;
  if (L.order == 0) {
    StateRhs rhs{d, p.u.data()};
    stats = run(rhs, L, p, y, r);
  } else {
    dispatch_width(L.w, [&](auto width) {
      constexpr int W = decltype(width)::value;
      if (explicit_rhs) {
        ExplicitRhs<W> rhs(d, L, p.u.data());
        stats = run(rhs, L, p, y, r);
      } else if (L.order == 1) {
        std::vector<Dual<W>> z(L.n);
        stats = run_directional(
            d, L, p, [](double v, int j) { return Dual<W>::variable(v, j); }, z, r);
        for (int i = 0; i < L.n; ++i) {
          y[i] = z[i].v;
          for (int j = 0; j < W; ++j) y[L.phi() + i * W + j] = z[i].d[j];
        }
      } else {
        constexpr int T = tri(W);
        std::vector<HyperDual<W>> z(L.n);
        stats = run_directional(
            d, L, p, [](double v, int j) { return HyperDual<W>::variable(v, j); }, z, r);
        for (int i = 0; i < L.n; ++i) {
          y[i] = z[i].v;
          for (int j = 0; j < W; ++j) y[L.phi() + i * W + j] = z[i].g[j];
          for (int k = 0; k < T; ++k) y[L.psi() + i * T + k] = z[i].h[k];
        }
      }
    });
  }
  require_success(name(), stats, p);
  add_stats(r, stats);
  r.xf.assign(y.begin(), y.begin() + L.n);
  if (L.order >= 1) {
    r.stm.resize(L.n * L.n);
    r.dxf_du.resize(L.n * L.m);
    for (int i = 0; i < L.n; ++i) {
      for (int j = 0; j < L.n; ++j) r.stm[i * L.n + j] = y[L.phi() + i * L.w + j];
      for (int j = 0; j < L.m; ++j) r.dxf_du[i * L.m + j] = y[L.phi() + i * L.w + L.n + j];
    }
  }
  if (L.order == 2) {
    const int T = tri(L.w);
    r.stt.resize(static_cast<std::size_t>(L.n) * L.n * L.n);
    for (int i = 0; i < L.n; ++i)
      for (int j = 0; j < L.n; ++j)
        for (int k = 0; k < L.n; ++k) r.stt[(i * L.n + j) * L.n + k] = y[L.psi() + i * T + sym_index(j, k, L.w)];
  }
  return r;
}

}  // namespace backends
SENS_END_NAMESPACE
