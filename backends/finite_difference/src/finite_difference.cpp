#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sens/backend_support.hpp>
#include <sens/backends/finite_difference.hpp>
#include <sens/diff/pointwise.hpp>
#include <sens/diff/stencils.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::finite_difference {

namespace {

class Backend final : public SensitivityBackend {
 public:
  Backend()
      : SensitivityBackend(
            {finite_difference::name,
             finite_difference::description,
             {1, 2},
             false,
             {{"stencil", "5", "3, 5 or 7 points (the paper's CD3, CD5, CD7)"},
              {"step", "auto",
               "relative step h_j = step * max(|z_j|, 1); auto: eps^(1/p) (first) and eps^(1/(p+1)) (second "
               "derivatives)"},
              {"mesh", "frozen",
               "frozen: perturbed runs replay the nominal mesh; adaptive: they re-run the step control"}}}) {}

  Result run(const Dynamics& d, const Problem& p) const override {
    const OptionValues opts(*this, p.options);
    const int points = static_cast<int>(opts.integer("stencil", 3, 7));
    if (points != 3 && points != 5 && points != 7) {
      throw Error(
          ErrorKind::invalid_input,
          fmt::format("backend 'finite-difference': option stencil must be 3, 5 or 7, but '{}' was given", points));
    }
    const diff::CentralStencil& st = diff::central_stencil(points);
    const bool frozen = opts.choice("mesh", {"frozen", "adaptive"}) == "frozen";
    const bool auto_step = opts.str("step") == "auto";
    const double step1 = auto_step ? diff::default_relative_step(st, 1) : opts.real("step", 1e-300, 1.0);
    const double step2 = auto_step ? diff::default_relative_step(st, 2) : step1;

    Result r = make_result(d, p);
    const int n = r.n, w = n + r.m;
    // The nominal run records the mesh that the perturbed runs of mesh=frozen replay.
    Problem nominal = p;
    nominal.record_mesh = true;
    Result nominal_result = make_result(d, p);
    PropagationMap map(finite_difference::name, d, nominal, nominal_result);
    const std::vector<double> z = map.nominal_inputs();
    r.xf = std::vector<double>(z.begin(), z.begin() + n);
    map(z.data(), r.xf.data());
    r.steps = nominal_result.steps;
    r.rejected_steps = nominal_result.rejected_steps;
    if (p.record_mesh) {
      r.mesh_t = nominal_result.mesh_t;
      r.mesh_h = nominal_result.mesh_h;
    }
    if (frozen) map.replay(&nominal_result.mesh_t, &nominal_result.mesh_h);

    auto steps_of = [&](double rel) {
      std::vector<double> h(static_cast<std::size_t>(w));
      for (int k = 0; k < w; ++k) h[k] = rel * std::max(std::abs(z[k]), 1.0);
      return h;
    };
    std::vector<double> jac(static_cast<std::size_t>(n) * w);
    diff::central_jacobian(map, st, w, n, z.data(), steps_of(step1).data(), jac.data());
    store_jacobian(r, jac);
    if (p.order == 2) {
      // The STT over x0: the centre of the pure stencils is F(z0) on the same map as the others.
      std::vector<double> centre(r.xf);
      if (frozen) map(z.data(), centre.data());
      std::vector<double> hess(static_cast<std::size_t>(n) * n * n);
      diff::central_hessian(map, st, w, n, n, z.data(), steps_of(step2).data(), centre.data(), hess.data());
      store_hessian(r, hess, n);
    }
    r.rhs_evaluations = nominal_result.rhs_evaluations;
    return r;
  }
};

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace backends::finite_difference
SENS_END_NAMESPACE
