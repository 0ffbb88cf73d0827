#include <sens/backend_support.hpp>
#include <sens/backends/dual.hpp>
#include <sens/diff/pointwise.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::dual {

namespace {

class Backend final : public SensitivityBackend {
 public:
  Backend() : SensitivityBackend({dual::name, dual::description, {1}, true, {}, true, true}) {}

  Result run(const Dynamics& d, const Problem& p) const override {
    (void)OptionValues(*this, p.options);  // refuses unknown options
    return propagate_in_duals(dual::name, d, p);
  }
};

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

Result propagate_in_duals(std::string_view backend, const Dynamics& d, const Problem& p) {
  Result r = make_result(d, p);
  PropagationMap map(backend, d, p, r);
  const int ny = map.outputs(), w = map.inputs();
  const std::vector<double> z = map.nominal_inputs();
  std::vector<double> y(static_cast<std::size_t>(ny)), jac(static_cast<std::size_t>(ny) * w);
  diff::dual_jacobian(map, w, ny, z.data(), y.data(), jac.data());
  map.store(r, y, &jac, nullptr, 0);
  return r;
}

}  // namespace backends::dual
SENS_END_NAMESPACE
