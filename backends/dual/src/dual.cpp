#include <sens/backend_support.hpp>
#include <sens/backends/dual.hpp>
#include <sens/diff/pointwise.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::dual {

namespace {

class Backend final : public SensitivityBackend {
 public:
  Backend() : SensitivityBackend({dual::name, dual::description, {1}, true, {}, true}) {}

  Result run(const Dynamics& d, const Problem& p) const override {
    (void)OptionValues(*this, p.options);  // refuses unknown options
    Result r = make_result(d, p);
    PropagationMap map(dual::name, d, p, r);
    const int n = map.outputs(), w = map.inputs();
    const std::vector<double> z = map.nominal_inputs();
    std::vector<double> jac(static_cast<std::size_t>(n) * w);
    r.xf.resize(static_cast<std::size_t>(n));
    diff::dual_jacobian(map, w, n, z.data(), r.xf.data(), jac.data());
    store_jacobian(r, jac);
    map.finish(r);
    return r;
  }
};

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace backends::dual
SENS_END_NAMESPACE
