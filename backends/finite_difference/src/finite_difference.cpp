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
               "relative step h_j = step * max(|z_j|, 1); auto: chosen per input from 9 candidates "
               "eps^(1/(p+1)) max(|z_j|, 1) 10^(-k/2), k = 0..8, the estimate that agrees best with its "
               "neighbours (second derivatives: that step times eps^(-1/((p+1)(p+2))))"},
              {"mesh", "frozen",
               "frozen: perturbed runs replay the nominal mesh; adaptive: they re-run the step control"}},
             true,
             true}) {}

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
    const double fixed_step = auto_step ? 0.0 : opts.real("step", 1e-300, 1.0);

    Result r = make_result(d, p);
    const int w = r.n + r.m + r.q;
    // The nominal run records the mesh that the perturbed runs of mesh=frozen replay.
    Problem nominal = p;
    nominal.record_mesh = true;
    Result nominal_result = make_result(d, p);
    PropagationMap map(finite_difference::name, d, nominal, nominal_result);
    const std::vector<double> z = map.nominal_inputs();
    const int ny = map.outputs();  // xf and the states at the output times
    std::vector<double> y(static_cast<std::size_t>(ny));
    map(z.data(), y.data());
    r.xf.assign(y.begin(), y.begin() + r.n);
    if (map.failed()) {  // the nominal run failed: its state at t_end is the partial result
      map.finish(r);
      return r;
    }
    r.steps = nominal_result.steps;
    r.rejected_steps = nominal_result.rejected_steps;
    if (p.record_mesh) {
      r.mesh_t = nominal_result.mesh_t;
      r.mesh_h = nominal_result.mesh_h;
    }
    if (frozen) map.replay(&nominal_result.mesh_t, &nominal_result.mesh_h);

    // Steps: fixed (step = h_rel, h_j = h_rel max(|z_j|, 1)), or searched per input (step = auto):
    // the classical eps^(1/(p+1)) rule assumes derivatives of every order of similar size, which a
    // long propagation is far from (the seed orbit's best CD5 step over 49 revolutions is ~100x
    // smaller), so it is only where the search starts.
    std::vector<double> h1(static_cast<std::size_t>(w)), h2(static_cast<std::size_t>(w));
    std::vector<double> jac(static_cast<std::size_t>(ny) * w), hess;
    if (auto_step) {
      for (int k = 0; k < w; ++k) h1[k] = diff::default_relative_step(st, 1) * std::max(std::abs(z[k]), 1.0);
      diff::central_jacobian_search(map, st, w, ny, z.data(), h1.data(), 9, 1.0 / std::sqrt(10.0), jac.data(),
                                    h1.data());
      const double second_over_first = diff::default_relative_step(st, 2) / diff::default_relative_step(st, 1);
      for (int k = 0; k < w; ++k) h2[k] = diff::representable_step(z[k], h1[k] * second_over_first);
    } else {
      for (int k = 0; k < w; ++k) h1[k] = h2[k] = fixed_step * std::max(std::abs(z[k]), 1.0);
      diff::central_jacobian(map, st, w, ny, z.data(), h1.data(), jac.data());
    }
    const int w2 = second_order_inputs(r);
    if (p.order == 2) {
      // The centre of the pure stencils is F(z0) on the same map as the others.
      std::vector<double> centre(y);
      if (frozen) map(z.data(), centre.data());
      hess.resize(static_cast<std::size_t>(ny) * w2 * w2);
      diff::central_hessian(map, st, w, w2, ny, z.data(), h2.data(), centre.data(), hess.data());
    }
    map.store(r, y, &jac, p.order == 2 ? &hess : nullptr, w2);
    if (auto_step) {
      std::string text = "finite-difference: steps (relative to max(|z_j|, 1)) chosen by the search:";
      for (int k = 0; k < w; ++k) text += fmt::format(" {:.1e}", h1[k] / std::max(std::abs(z[k]), 1.0));
      r.diagnostics.push_back(text);
    }
    r.rhs_evaluations = nominal_result.rhs_evaluations;
    if (map.failed()) {  // a perturbed run failed: the differences mean nothing
      r.stm.clear();
      r.dxf_du.clear();
      r.dxf_dp.clear();
      r.stt.clear();
      r.d2xf_dz2.clear();
      r.outputs.clear();
      r.diagnostics.push_back("finite-difference: a perturbed run failed; only xf is given");
    }
    return r;
  }
};

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace backends::finite_difference
SENS_END_NAMESPACE
