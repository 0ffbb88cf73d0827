// A bad plugin: a model whose Dynamics reports an impossible state dimension
// (SENS_TEST_STATE_DIM: 0 or -1), which the host must refuse at load instead of listing it.
#include <sens/model.hpp>
#include <sens/model_adapter.hpp>
#include <sens/plugin/define.hpp>

namespace {
struct One {
  static constexpr const char* name = SENS_TEST_MODEL_NAME;
  static constexpr const char* description = "reports an impossible state dimension (test model)";
  static constexpr int state_dim = 1, control_dim = 0, param_count = 0;
  static constexpr sens::ParamSpec* params = nullptr;
  static constexpr sens::StateLayout layout = sens::StateLayout::generic;
  template <class T>
  static void rhs(double /*t*/, const T* x, const T* /*u*/, const double* /*p*/, T* dxdt) {
    dxdt[0] = -x[0];
  }
};

// Forwards everything to a valid model but the state dimension.
class BadDims final : public sens::Dynamics {
 public:
  std::string_view name() const override { return m_inner.name(); }
  int state_dim() const override { return SENS_TEST_STATE_DIM; }
  int control_dim() const override { return 0; }
  sens::StateLayout layout() const override { return m_inner.layout(); }
  std::string state_name(int i) const override { return m_inner.state_name(i); }
  std::string state_unit(int i) const override { return m_inner.state_unit(i); }
  std::string control_name(int j) const override { return m_inner.control_name(j); }
  std::string control_unit(int j) const override { return m_inner.control_unit(j); }
  bool parameter_derivatives() const override { return false; }
  std::span<const sens::ParamSpec> parameter_specs() const override { return {}; }
  std::string_view device_source() const override { return {}; }
  std::string_view device_type_name() const override { return {}; }
  int output_dim() const override { return 0; }
  std::span<const char* const> output_names() const override { return {}; }
#define SENS_FORWARD(S)                                                                 \
  void rhs(double t, const S* x, const S* u, const double* p, S* dxdt) const override { \
    m_inner.rhs(t, x, u, p, dxdt);                                                      \
  }                                                                                     \
  void outputs(double, const S*, const S*, const double*, S*) const override {}
  SENS_FOR_EACH_SCALAR(SENS_FORWARD)
#undef SENS_FORWARD
#define SENS_FORWARD_P(S) \
  void rhs(double t, const S* x, const S* u, const S* p, S* dxdt) const override { m_inner.rhs(t, x, u, p, dxdt); }
  SENS_FOR_EACH_DERIVATIVE_SCALAR(SENS_FORWARD_P)
#undef SENS_FORWARD_P

 private:
  sens::ModelDynamics<One> m_inner;
};

void* create(char* error, size_t error_size) {
  return sens::detail::guarded_create([] { return static_cast<sens::Dynamics*>(new BadDims); }, error, error_size);
}
void destroy(void* object) { delete static_cast<sens::Dynamics*>(object); }
}  // namespace

extern "C" SENS_PLUGIN_EXPORT const sens_plugin_entry_v sens_plugin_entry = {
    SENS_ABI_VERSION, SENS_PLUGIN_MODEL, SENS_TEST_MODEL_NAME, One::description, SENS_BUILD_INFO, &create, &destroy};
