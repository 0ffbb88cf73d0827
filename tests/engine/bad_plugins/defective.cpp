// Not broken as a plugin, broken as a backend on request: `variational` with one defect chosen by
// its option `defect`, for the host's defences (sens::propagate's result checks, its catching of
// foreign exceptions, validate's failed rows, the order hint):
//   none             behaves as variational
//   short_xf         returns one xf value too few (the sizes disagree with the dimension)
//   no_dxf_du        returns no dxf/du for a model with controls
//   nan_stm          puts a NaN into the STM
//   throw_int        throws an int (not a std::exception)
//   throw_std        throws a std::runtime_error
//   unsupported      throws Error(unsupported) for a reason that is not the order
// It claims orders 0 and 1 only, for the order hint.
#include <memory>
#include <sens/backends/variational.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <sens/plugin/define.hpp>
#include <stdexcept>

namespace defective {

inline constexpr const char* name = "defective";
inline constexpr const char* description = "variational with a defect chosen by option defect (test backend)";

namespace {
class Backend final : public sens::SensitivityBackend {
 public:
  Backend() : Backend(sens::backends::variational::create()) {}
  explicit Backend(std::unique_ptr<sens::SensitivityBackend> inner)
      : SensitivityBackend({defective::name,
                            defective::description,
                            {0, 1},
                            true,
                            {{"defect", "none", "none|short_xf|no_dxf_du|nan_stm|throw_int|throw_std|unsupported"}}}),
        m_inner(std::move(inner)) {}
  sens::Result run(const sens::Dynamics& d, const sens::Problem& p) const override {
    const sens::OptionValues opts(*this, p.options);
    const std::string defect =
        opts.choice("defect", {"none", "short_xf", "no_dxf_du", "nan_stm", "throw_int", "throw_std", "unsupported"});
    if (defect == "throw_int") throw 42;
    if (defect == "throw_std") throw std::runtime_error("the defective backend threw on purpose");
    if (defect == "unsupported")
      throw sens::Error(sens::ErrorKind::unsupported, "backend 'defective' does not support this model's layout");
    sens::Problem q = p;
    q.options.clear();
    sens::Result r = sens::propagate(d, *m_inner, q);
    if (defect == "short_xf") r.xf.pop_back();
    if (defect == "no_dxf_du") r.dxf_du.clear();
    if (defect == "nan_stm" && !r.stm.empty()) r.stm[1] = std::numeric_limits<double>::quiet_NaN();
    return r;
  }

 private:
  std::unique_ptr<sens::SensitivityBackend> m_inner;
};
}  // namespace

std::unique_ptr<sens::SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace defective

SENS_DEFINE_BACKEND_PLUGIN(defective)
