// sens: the abstract Dynamics, where models and backends meet.
//
// Models never see backends and backends never see model types: a backend integrates
// dx/dt = f(t, x, u; p) through this interface only. Each member of the scalar family
// (scalar_family.hpp) has its own virtual rhs(); the model adapter (model_adapter.hpp) implements
// all of them from the model's one templated source.
#pragma once

#include <complex>
#include <sens/config.hpp>
#include <sens/model.hpp>
#include <sens/scalar_family.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE

class Dynamics {
 public:
  virtual ~Dynamics();

  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] virtual std::string_view description() const = 0;
  [[nodiscard]] virtual int state_dim() const = 0;
  [[nodiscard]] virtual int control_dim() const = 0;
  [[nodiscard]] virtual StateLayout layout() const = 0;

  // Named parameters, their defaults and current values (in the order of parameter_specs()).
  [[nodiscard]] virtual std::span<const ParamSpec> parameter_specs() const = 0;
  [[nodiscard]] virtual std::span<const double> parameters() const = 0;
  // Throws Error(not_found) naming the accepted names, or Error(invalid_input) for a non-finite
  // value.
  virtual void set_parameter(std::string_view name, double value) = 0;

  // The model's source text and the name of its C++ type, for run-time GPU compilation (NVRTC);
  // empty when the model ships none.
  [[nodiscard]] virtual std::string_view device_source() const = 0;
  [[nodiscard]] virtual std::string_view device_type_name() const = 0;

  // dxdt = f(t, x, u). x and dxdt hold state_dim() values, u holds control_dim() values (may be
  // nullptr when control_dim() == 0). No allocation, no exceptions on this path.
#define SENS_DECLARE_RHS(S) virtual void rhs(double t, const S* x, const S* u, S* dxdt) const = 0;
  SENS_FOR_EACH_SCALAR(SENS_DECLARE_RHS)
#undef SENS_DECLARE_RHS

  // Optional outputs y = g(t, x, u) a model may define beside its dynamics (the shuttle's heating
  // rate), for path constraints in optimal control; output_dim() == 0 when there are none.
  [[nodiscard]] virtual int output_dim() const = 0;
  [[nodiscard]] virtual std::span<const char* const> output_names() const = 0;
#define SENS_DECLARE_OUTPUTS(S) virtual void outputs(double t, const S* x, const S* u, S* y) const = 0;
  SENS_FOR_EACH_SCALAR(SENS_DECLARE_OUTPUTS)
#undef SENS_DECLARE_OUTPUTS

 protected:
  Dynamics() = default;
  Dynamics(const Dynamics&) = default;
  Dynamics& operator=(const Dynamics&) = default;
};

// Partial derivatives of the right-hand side at (t, x, u), from the model's single source through
// dual (first) and hyper-dual (second) numbers. Row-major:
//   fx[i*n + j] = d f_i / d x_j,  fu[i*m + j] = d f_i / d u_j,
//   fzz[i*w*w + j*w + k] = d2 f_i / dz_j dz_k with z = (x, u), w = n + m.
struct RhsDerivatives {
  std::vector<double> f, fx, fu, fzz;
};
[[nodiscard]] RhsDerivatives rhs_derivatives(const Dynamics& d, double t, std::span<const double> x,
                                             std::span<const double> u, int order);

SENS_END_NAMESPACE
