#include <algorithm>
#include <cmath>
#include <sens/backend_support.hpp>
#include <sens/backends/complex_step.hpp>
#include <sens/diff/pointwise.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::complex_step {

namespace {

class Backend final : public SensitivityBackend {
 public:
  Backend()
      : SensitivityBackend({complex_step::name,
                            complex_step::description,
                            {1},
                            true,
                            {{"step", "1e-30", "imaginary perturbation h (relative to max(|z_j|, 1))"}},
                            true,
                            true}) {}

  Result run(const Dynamics& d, const Problem& p) const override {
    const OptionValues opts(*this, p.options);
    const double step = opts.real("step", 1e-300, 1e-2);
    Result r = make_result(d, p);
    PropagationMap map(complex_step::name, d, p, r);
    const int ny = map.outputs(), w = map.inputs();
    const std::vector<double> z = map.nominal_inputs();
    std::vector<double> steps(static_cast<std::size_t>(w)), y(static_cast<std::size_t>(ny)),
        jac(static_cast<std::size_t>(ny) * w);
    for (int k = 0; k < w; ++k) steps[k] = step * std::max(std::abs(z[k]), 1.0);
    diff::complex_step_jacobian(map, w, ny, z.data(), steps.data(), y.data(), jac.data());
    map.store(r, y, &jac, nullptr, 0);
    return r;
  }
};

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace backends::complex_step
SENS_END_NAMESPACE
