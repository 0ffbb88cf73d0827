// sens: the abstract Dynamics, where models and backends meet.
//
// Models never see backends and backends never see model types: a backend integrates
// dx/dt = f(t, x, u; p) through this interface only. Each member of the scalar family
// (scalar_family.hpp) has its own virtual rhs(); the model adapter (model_adapter.hpp) implements
// all of them from the model's one templated source.
//
// A Dynamics object holds no mutable state: the parameter values p come with every call (they
// belong to the Problem), so one loaded model serves any number of threads at once.
#pragma once

#include <complex>
#include <sens/config.hpp>
#include <sens/integrator/options.hpp>
#include <sens/model.hpp>
#include <sens/scalar_family.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

SENS_BEGIN_NAMESPACE

// An observer of the accepted steps of a compiled state integration (Dynamics::integrate_compiled),
// type-erased so that it crosses the plugin boundary: fn(ctx, t_j, h_j, x_j, x_j+1) after each
// accepted step, x_j being the state at the start of the step (valid during the call only);
// false stops the integration (status cancelled). fn == nullptr observes nothing.
struct StepObserver {
  bool (*fn)(void* ctx, double t, double h, const double* x, const double* x_next) = nullptr;
  void* ctx = nullptr;
};

class Dynamics {
 public:
  virtual ~Dynamics();

  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] virtual int state_dim() const = 0;
  [[nodiscard]] virtual int control_dim() const = 0;
  [[nodiscard]] virtual StateLayout layout() const = 0;

  // Names and units of the state and control components, as the model declares them
  // (state_names / state_units / control_names / control_units); "x0", "x1", ... ("u0", ...) and ""
  // for those it does not name.
  [[nodiscard]] virtual std::string state_name(int i) const = 0;
  [[nodiscard]] virtual std::string state_unit(int i) const = 0;
  [[nodiscard]] virtual std::string control_name(int j) const = 0;
  [[nodiscard]] virtual std::string control_unit(int j) const = 0;

  // Named parameters with their defaults and accepted ranges; p of rhs() holds their values in
  // this order.
  [[nodiscard]] virtual std::span<const ParamSpec> parameter_specs() const = 0;

  // The model's source text and the name of its C++ type, for run-time GPU compilation (NVRTC);
  // empty when the model ships none.
  [[nodiscard]] virtual std::string_view device_source() const = 0;
  [[nodiscard]] virtual std::string_view device_type_name() const = 0;

  // dxdt = f(t, x, u; p). x and dxdt hold state_dim() values, u holds control_dim() values (may be
  // nullptr when control_dim() == 0), p the parameter_specs().size() parameter values. No
  // allocation, no exceptions on this path.
#define SENS_DECLARE_RHS(S) virtual void rhs(double t, const S* x, const S* u, const double* p, S* dxdt) const = 0;
  SENS_FOR_EACH_SCALAR(SENS_DECLARE_RHS)
#undef SENS_DECLARE_RHS

  // The same with the parameters in the scalar S, for derivatives with respect to them. When
  // parameter_derivatives() is false the model takes its parameters as double only, and these
  // evaluate f at the value parts of p (derivatives with respect to p then come out zero: the
  // engine refuses Problem::wrt for such a model instead).
  [[nodiscard]] virtual bool parameter_derivatives() const = 0;
#define SENS_DECLARE_RHS_P(S) virtual void rhs(double t, const S* x, const S* u, const S* p, S* dxdt) const = 0;
  SENS_FOR_EACH_DERIVATIVE_SCALAR(SENS_DECLARE_RHS_P)
#undef SENS_DECLARE_RHS_P

  // The adaptive integration of the plain double state x (state_dim() values, in/out) from t0 to
  // tf with the controls u and the parameters p of rhs(), compiled where the model is: the
  // integrator of erk.hpp (the method of opt) instantiated for the model's dimension with
  // its rhs inlined, so no indirect call per stage. The same IEEE operations in the same order as
  // integrate_adaptive over rhs(), hence the same steps, the same bits and the same stats. Returns
  // false, touching nothing, when this Dynamics has none (the default: a Dynamics written by hand
  // gets the generic driver); true with the outcome in stats otherwise. The caller has checked the
  // arguments (integrate_adaptive's checks; backend_support.hpp, integrate_double). Exceptions from
  // the observer pass through.
  [[nodiscard]] virtual bool integrate_compiled(double t0, double tf, double* x, const double* u, const double* p,
                                                const IntegratorOptions& opt, StepObserver obs,
                                                IntegrationStats& stats) const;

  // Optional outputs y = g(t, x, u; p) a model may define beside its dynamics (the shuttle's
  // heating rate), for path constraints in optimal control; output_dim() == 0 when there are none.
  [[nodiscard]] virtual int output_dim() const = 0;
  [[nodiscard]] virtual std::span<const char* const> output_names() const = 0;
#define SENS_DECLARE_OUTPUTS(S) virtual void outputs(double t, const S* x, const S* u, const double* p, S* y) const = 0;
  SENS_FOR_EACH_SCALAR(SENS_DECLARE_OUTPUTS)
#undef SENS_DECLARE_OUTPUTS

 protected:
  Dynamics() = default;
  Dynamics(const Dynamics&) = default;
  Dynamics& operator=(const Dynamics&) = default;
};

// The model's default parameter values, in the order of parameter_specs().
[[nodiscard]] std::vector<double> default_parameters(const Dynamics& d);

// The position of parameter `name` in parameter_specs(); throws Error(not_found) naming the
// model's parameters.
[[nodiscard]] int parameter_index(const Dynamics& d, std::string_view name);

// Throws Error(invalid_input) naming the parameter, the model and the accepted range unless value
// is finite and within the range the model declares for parameter `index`.
void check_parameter(const Dynamics& d, int index, double value);

SENS_END_NAMESPACE
