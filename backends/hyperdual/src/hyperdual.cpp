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
                            true,
                            true}) {}

  Result run(const Dynamics& d, const Problem& p) const override {
    const OptionValues opts(*this, p.options);
    return propagate_in_hyperduals(hyperdual::name, d, p, opts.choice("mode", {"vector", "pairs"}) == "pairs");
  }
};

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

Result propagate_in_hyperduals(std::string_view backend, const Dynamics& d, const Problem& p, bool pairs) {
  Result r = make_result(d, p);
  PropagationMap map(backend, d, p, r);
  const int ny = map.outputs(), w = map.inputs();
  const std::vector<double> z = map.nominal_inputs();
  std::vector<double> y(static_cast<std::size_t>(ny)), jac(static_cast<std::size_t>(ny) * w), hess;
  int w2 = w;
  if (pairs) {
    // One run per input for the first derivatives, plus w2(w2-1)/2 pair runs for the second
    // (w2: all inputs; that is the state alone without controls or wrt parameters).
    w2 = second_order_inputs(r);
    hess.resize(p.order == 2 ? static_cast<std::size_t>(ny) * w2 * w2 : 0);
    diff::hyperpair_derivatives(map, w, ny, z.data(), p.order, w2, y.data(), jac.data(), hess.data());
  } else {
    hess.resize(static_cast<std::size_t>(ny) * w * w);
    diff::hyperdual_hessian(map, w, ny, z.data(), y.data(), jac.data(), hess.data());
  }
  map.store(r, y, &jac, p.order == 2 ? &hess : nullptr, w2);
  return r;
}

}  // namespace backends::hyperdual
SENS_END_NAMESPACE
