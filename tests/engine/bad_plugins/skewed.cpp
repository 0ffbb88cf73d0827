// Not broken as a plugin, wrong as a backend: it claims to be exact but perturbs one STM entry by
// a relative 1e-9, so `sens validate` must report it as a MISMATCH and exit non-zero.
#include <memory>
#include <sens/backends/variational.hpp>
#include <sens/engine.hpp>
#include <sens/plugin/define.hpp>

namespace skewed {

inline constexpr const char* name = "skewed";
inline constexpr const char* description = "variational with STM[0][0] off by 1e-9 (test backend)";

namespace {
class Backend final : public sens::SensitivityBackend {
 public:
  Backend() : Backend(sens::backends::variational::create()) {}
  explicit Backend(std::unique_ptr<sens::SensitivityBackend> inner)
      : SensitivityBackend({skewed::name, skewed::description, {0, 1, 2}, true, inner->options()}),
        m_inner(std::move(inner)) {}
  sens::Result run(const sens::Dynamics& d, const sens::Problem& p) const override {
    sens::Result r = sens::propagate(d, *m_inner, p);
    if (!r.stm.empty()) r.stm[0] *= 1.0 + 1e-9;
    return r;
  }

 private:
  std::unique_ptr<sens::SensitivityBackend> m_inner;
};
}  // namespace

std::unique_ptr<sens::SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace skewed

SENS_DEFINE_BACKEND_PLUGIN(skewed)
