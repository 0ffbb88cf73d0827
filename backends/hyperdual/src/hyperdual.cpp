#include <sens/backend_support.hpp>
#include <sens/backends/hyperdual.hpp>
#include <sens/diff/pointwise.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::hyperdual {

namespace {

class Backend final : public SensitivityBackend {
 public:
  Backend()
      : SensitivityBackend({hyperdual::name,
                            hyperdual::description,
                            {1, 2},
                            true,
                            {{"mode", "vector",
                              "vector: one propagation in HyperDual<n+m> gives the whole tensor; "
                              "pairs: the paper's four-part hyper-dual number, one propagation per (j,k), j <= k"}},
                            true}) {}

  Result run(const Dynamics& d, const Problem& p) const override {
    const OptionValues opts(*this, p.options);
    const bool pairs = opts.choice("mode", {"vector", "pairs"}) == "pairs";
    Result r = make_result(d, p);
    PropagationMap map(hyperdual::name, d, p, r);
    const int n = map.outputs(), w = map.inputs();
    const std::vector<double> z = map.nominal_inputs();
    std::vector<double> jac(static_cast<std::size_t>(n) * w);
    r.xf.resize(static_cast<std::size_t>(n));
    if (pairs) {
      // One run per input for the first derivatives, plus w2(w2-1)/2 pair runs for the second
      // (w2: the state, or all inputs when there are controls or wrt parameters).
      const int w2 = second_order_inputs(r);
      std::vector<double> hess(p.order == 2 ? static_cast<std::size_t>(n) * w2 * w2 : 0);
      diff::hyperpair_derivatives(map, w, n, z.data(), p.order, w2, r.xf.data(), jac.data(), hess.data());
      store_jacobian(r, jac);
      if (p.order == 2) store_hessian(r, hess, w2);
    } else {
      std::vector<double> hess(static_cast<std::size_t>(n) * w * w);
      diff::hyperdual_hessian(map, w, n, z.data(), r.xf.data(), jac.data(), hess.data());
      store_jacobian(r, jac);
      if (p.order == 2) store_hessian(r, hess, w);
    }
    map.finish(r);
    return r;
  }
};

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace backends::hyperdual
SENS_END_NAMESPACE
