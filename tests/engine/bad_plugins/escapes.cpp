// Not broken: a valid model whose description and parameter unit hold a newline, a carriage
// return and terminal escape sequences; `sens list` must print them escaped, on one line.
#include <sens/model.hpp>
#include <sens/plugin/define.hpp>

namespace {
struct Escapes {
  static constexpr const char* name = "escapes";
  static constexpr const char* description =
      "line one\nline two\r\x1b[31mred\x1b[0m \xc2\x9b"
      "2J";
  static constexpr int state_dim = 1, control_dim = 0, param_count = 1;
  static constexpr sens::ParamSpec params[param_count] = {{"k", 0.1, "1/s\x1b]0;title\x07", "rate"}};
  static constexpr sens::StateLayout layout = sens::StateLayout::generic;
  template <class T>
  static void rhs(double /*t*/, const T* x, const T* /*u*/, const double* p, T* dxdt) {
    dxdt[0] = -p[0] * x[0];
  }
};
}  // namespace

SENS_DEFINE_MODEL_PLUGIN(Escapes, "", "")
