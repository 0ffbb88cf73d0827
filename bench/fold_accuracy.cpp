// sens_fold_accuracy: how far each way of forming the STM of the same discrete map is from a
// quad-precision reference, on the seed orbit over many revolutions (docs/gpu.md, "Accuracy").
//
// The mesh and the states x_j are those of sens's own RK8(7)13M state integration (double). The
// reference re-takes every step j from x_j in __float128 (two-body state and explicit variational
// equations Phi' = A(x) Phi on the same tableau, whose double coefficients define the method) and
// multiplies the step maps in __float128. Compared, as max|a - b| / max|b| of the STM:
//   dual           the `dual` backend (step-by-step Dual<6> integration)
//   fold           the per-step maps (stepwise.hpp, D form) folded one by one (reduce=sequential)
//   chunked C      chunks of C steps folded, then the chunk maps folded (reduce=chunked, chunk=C)
//   tree           the binary-counter tree of all per-step maps (reduce=tree)
//   dual+kahan, fold+kahan   the same two with compensated (Kahan) summation of each step's update
//                  Phi + increment (dual+kahan is what `dual` does, the compensated update)
//   chunked C+comp chunked C with the running product of the chunk maps compensated
//                  (Kahan summation of each fold's increment): a candidate, not done
// The mesh is that of the (compensated) state integration, the default.
// Usage: sens_fold_accuracy [REVOLUTIONS=100] [plain]   (plain: the state integration without
// compensated summation, IntegratorOptions::compensated = false)
#include <quadmath.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sens/backends/stepwise.hpp>
#include <sens/backends/stepwise_host.hpp>
#include <sens/elements.hpp>
#include <sens/integrator/integrate.hpp>
#include <sens/models/two_body.hpp>
#include <string>
#include <vector>

namespace {

using Quad = __float128;
constexpr double mu = 398600.4418;

struct TwoBodyRhs {  // the model's own source (models/two_body.hpp), for any scalar
  template <class S>
  void operator()(double t, const S* x, const S* u, S* dx) const {
    sens::models::TwoBody::rhs<S>(t, x, u, &mu, dx);
  }
  template <class S>
  void operator()(double t, const S* x, S* dx) const {
    (*this)(t, x, static_cast<const S*>(nullptr), dx);
  }
};

// z = (x, Phi row-major): x' = f(x), Phi' = A(x) Phi, A = [0 I; G 0], G = mu (3 r r^T / r^5 - I / r^3).
void augmented_rhs(const Quad* z, Quad* dz) {
  const Quad r2 = z[0] * z[0] + z[1] * z[1] + z[2] * z[2];
  const Quad r = sqrtq(r2), r3 = r2 * r, r5 = r3 * r2;
  Quad g[3][3];
  for (int i = 0; i < 3; ++i) {
    dz[i] = z[3 + i];
    dz[3 + i] = -Quad(mu) * z[i] / r3;
    for (int j = 0; j < 3; ++j) g[i][j] = Quad(mu) * (3 * z[i] * z[j] / r5 - (i == j ? 1 / r3 : Quad(0)));
  }
  const Quad* phi = z + 6;
  Quad* dphi = dz + 6;
  for (int c = 0; c < 6; ++c)
    for (int i = 0; i < 3; ++i) {
      dphi[i * 6 + c] = phi[(3 + i) * 6 + c];
      Quad s = 0;
      for (int k = 0; k < 3; ++k) s += g[i][k] * phi[k * 6 + c];
      dphi[(3 + i) * 6 + c] = s;
    }
}

// The 6x6 map of one RK8(7)13M step of size h from x, in quad precision.
void quad_step_map(const double* x, double h, Quad* map) {
  constexpr int n = 42;
  Quad z[n], k[13][n], y[n];
  for (int i = 0; i < 6; ++i) z[i] = x[i];
  for (int i = 0; i < 36; ++i) z[6 + i] = (i % 7 == 0) ? 1 : 0;
  augmented_rhs(z, k[0]);
  for (int s = 1; s < 13; ++s) {
    for (int i = 0; i < n; ++i) {
      Quad a = 0;
      for (int l = 0; l < s; ++l) a += Quad(sens::Rk87Tableau::a[s][l]) * k[l][i];
      y[i] = z[i] + Quad(h) * a;
    }
    augmented_rhs(y, k[s]);
  }
  for (int i = 0; i < 36; ++i) {
    Quad a = 0;
    for (int l = 0; l < 13; ++l) a += Quad(sens::Rk87Tableau::b[l]) * k[l][6 + i];
    map[i] = z[6 + i] + Quad(h) * a;
  }
}

void kahan_add(double& sum, double& comp, double v) {
  const double y = v - comp;
  const double t = sum + y;
  comp = (t - sum) - y;
  sum = t;
}

// acc <- later o acc for D (order 1), the running entry and each increment Db + Db Da added with
// compensation (comp: the rounding error of the previous additions).
void compose_compensated(const double* db, double* acc, double* comp) {
  double inc[36];
  for (int e = 0; e < 36; ++e) {
    double s = 0;
    for (int l = 0; l < 6; ++l) s += db[(e / 6) * 6 + l] * acc[l * 6 + e % 6];
    inc[e] = db[e] + s;
  }
  for (int e = 0; e < 36; ++e) kahan_add(acc[e], comp[e], inc[e]);
}

std::vector<double> plus_identity(std::vector<double> d) {
  for (int i = 0; i < 6; ++i) d[i * 6 + i] += 1.0;
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  const double revs = argc > 1 ? std::atof(argv[1]) : 100.0;
  const bool plain = argc > 2 && std::string(argv[2]) == "plain";  // the mesh of the plain update
  if (!(revs > 0)) {
    std::fprintf(stderr, "sens_fold_accuracy: REVOLUTIONS must be a positive number, got '%s'\n", argv[1]);
    return 1;
  }
  constexpr double deg = 3.14159265358979323846 / 180.0;
  const auto x0 = sens::elements_to_cartesian({8300.0, 0.49, 35 * deg, 20 * deg, 9 * deg, 0.0}, mu);
  const double period = 2 * 3.14159265358979323846 * std::sqrt(std::pow(8300.0, 3) / mu);

  std::vector<double> ts, hs, xs, xf(x0.begin(), x0.end());
  TwoBodyRhs f;
  sens::IntegratorWorkspace<double> ws(6);
  sens::IntegratorOptions opt;
  opt.rtol = opt.atol = 1e-14;
  opt.compensated = !plain;
  auto obs = [&](double t, double h, const double* x, const double*) {
    ts.push_back(t);
    hs.push_back(h);
    xs.insert(xs.end(), x, x + 6);
  };
  const auto st = sens::integrate_adaptive(f, 6, 6, 0.0, revs * period, xf.data(), opt, ws, obs);
  if (st.status != sens::IntegrationStatus::success) {
    std::fprintf(stderr, "sens_fold_accuracy: the state integration failed\n");
    return 1;
  }
  const long steps = static_cast<long>(ts.size());

  std::vector<Quad> ref(36), qmap(36), tmp(36);
  for (int i = 0; i < 36; ++i) ref[i] = (i % 7 == 0) ? 1 : 0;
  std::vector<double> maps(36 * static_cast<std::size_t>(steps));
  for (long j = 0; j < steps; ++j) {
    quad_step_map(&xs[6 * j], hs[j], qmap.data());
    for (int i = 0; i < 6; ++i)
      for (int c = 0; c < 6; ++c) {
        Quad s = 0;
        for (int k = 0; k < 6; ++k) s += qmap[i * 6 + k] * ref[k * 6 + c];
        tmp[i * 6 + c] = s;
      }
    ref.swap(tmp);
    sens::stepwise::step_map1<6, 6>(f, 6, 6, ts[j], hs[j], &xs[6 * j], nullptr, &maps[36 * j], nullptr);
  }
  auto error = [&](const std::vector<double>& phi) {
    double scale = 0, worst = 0;
    for (int i = 0; i < 36; ++i) {
      scale = std::max(scale, std::fabs(static_cast<double>(ref[i])));
      worst = std::max(worst, std::fabs(static_cast<double>(Quad(phi[i]) - ref[i])));
    }
    return worst / scale;
  };

  // Step-by-step Dual<6> integration on the mesh, seeded with Phi (what `dual` computes).
  auto dual = [&](bool kahan) {
    std::vector<double> phi = plus_identity(std::vector<double>(36, 0.0)), comp(36, 0.0);
    for (long j = 0; j < steps; ++j) {
      sens::Dual<6> x[6], k[13 * 6], y[6], dx[6];
      for (int i = 0; i < 6; ++i) {
        x[i].v = xs[6 * j + i];
        for (int c = 0; c < 6; ++c) x[i].d[c] = phi[i * 6 + c];
      }
      sens::erk::step_increment(f, 6, ts[j], hs[j], static_cast<const sens::Dual<6>*>(x), dx, k, y);
      for (int e = 0; e < 36; ++e) {
        if (kahan) {
          kahan_add(phi[e], comp[e], dx[e / 6].d[e % 6]);
        } else {
          phi[e] += dx[e / 6].d[e % 6];
        }
      }
    }
    return phi;
  };
  auto chunked = [&](long chunk) {
    std::vector<double> acc(36, 0.0), part(36), scratch(36), next(36);
    for (long first = 0; first < steps; first += chunk) {
      sens::fold_range(6, 1, &maps[36 * first], std::min(chunk, steps - first), part.data(), scratch.data());
      sens::compose_map(6, 1, part.data(), acc.data(), next.data());
      acc.swap(next);
    }
    return plus_identity(acc);
  };
  auto chunked_comp = [&](long chunk) {  // the chunk maps' running product compensated
    std::vector<double> acc(36, 0.0), comp(36, 0.0), part(36), scratch(36);
    for (long first = 0; first < steps; first += chunk) {
      sens::fold_range(6, 1, &maps[36 * first], std::min(chunk, steps - first), part.data(), scratch.data());
      compose_compensated(part.data(), acc.data(), comp.data());
    }
    return plus_identity(acc);
  };
  auto fold_kahan = [&] {
    std::vector<double> d(36, 0.0), comp(36, 0.0), inc(36);
    for (long j = 0; j < steps; ++j) {
      const double* db = &maps[36 * j];
      for (int e = 0; e < 36; ++e) {  // increment Db + Db D, from the running D
        double s = 0;
        for (int l = 0; l < 6; ++l) s += db[(e / 6) * 6 + l] * d[l * 6 + e % 6];
        inc[e] = db[e] + s;
      }
      for (int e = 0; e < 36; ++e) kahan_add(d[e], comp[e], inc[e]);
    }
    return plus_identity(d);
  };

  std::printf(
      "seed orbit, %g revolutions, %ld steps at rtol = atol = 1e-14; STM error against the quad-precision product\n",
      revs, steps);
  std::printf("  %-14s %.3e\n", "dual", error(dual(false)));
  std::printf("  %-14s %.3e\n", "fold", error(chunked(1)));
  for (long c : {8L, 16L, 32L, 128L}) std::printf("  chunked %-6ld %.3e\n", c, error(chunked(c)));
  std::printf("  %-14s %.3e\n", "tree", error(plus_identity(sens::stepwise::tree_reduce(6, 1, maps.data(), steps))));
  std::printf("  %-14s %.3e\n", "dual+kahan", error(dual(true)));
  std::printf("  %-14s %.3e\n", "fold+kahan", error(fold_kahan()));
  for (long c : {1L, 8L, 16L, 32L}) std::printf("  chunked %-3ld+comp %.3e\n", c, error(chunked_comp(c)));
  auto diff = [](const std::vector<double>& a, const std::vector<double>& b) {
    double scale = 0, worst = 0;
    for (int i = 0; i < 36; ++i) {
      scale = std::max(scale, std::fabs(b[i]));
      worst = std::max(worst, std::fabs(a[i] - b[i]));
    }
    return worst / scale;
  };
  const auto dk = dual(true);
  std::printf("differences from dual+kahan (what `sens validate` reports):\n");
  std::printf("  %-14s %.3e\n", "dual", diff(dual(false), dk));
  std::printf("  %-14s %.3e\n", "chunked 16", diff(chunked(16), dk));
  std::printf("  %-14s %.3e\n", "fold+kahan", diff(fold_kahan(), dk));
  for (long c : {1L, 8L, 16L, 32L}) std::printf("  chunked %-3ld+comp %.3e\n", c, diff(chunked_comp(c), dk));
  return 0;
}
