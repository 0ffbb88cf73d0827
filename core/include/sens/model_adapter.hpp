// sens: the model adapter. Turns one templated model struct (see model.hpp) into the abstract
// Dynamics for every scalar of the closed family, from that single source.
//
// What a model is (the concept sens::Model): a struct with
//   static constexpr const char* name;            required
//   static constexpr int state_dim;               required, >= 1
//   template <class T> static void rhs(double t, const T* x, const T* u, const double* p, T* dxdt);
//                                                 required; or template <class T, class P> with
//                                                 const P* p, which also gives derivatives with
//                                                 respect to the parameters (P = T then)
// and optionally description, control_dim (0), param_count + params (none), layout (generic),
// state_names / state_units (state_dim entries), control_names / control_units, and outputs
// (output_dim, output_names, outputs<T>(t, x, u, p, y)). A struct that misses a required member
// fails to compile with one static_assert naming it.
#pragma once

#include <array>
#include <concepts>
#include <sens/dynamics.hpp>
#include <sens/integrator/erk.hpp>
#include <sens/integrator/methods.hpp>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

SENS_BEGIN_NAMESPACE

namespace detail {

template <class M>
concept ModelHasName = requires {
  { M::name } -> std::convertible_to<const char*>;
};
template <class M>
concept ModelHasStateDim = requires {
  { M::state_dim } -> std::convertible_to<int>;
};
template <class M>
concept ModelHasRhs = requires(const double* x, const double* p, double* dxdt) {
  M::template rhs<double>(0.0, x, x, p, dxdt);
};
template <class M, class S>
concept ModelTakesScalarParameters = requires(const S* x, const S* p, S* dxdt) {
  M::template rhs<S>(0.0, x, x, p, dxdt);
};
template <class M>
concept ModelWithOutputs = requires {
  { M::output_dim } -> std::convertible_to<int>;
  M::output_names;
};

// The model's optional members, with their defaults.
template <class M>
struct ModelTraits {
  static constexpr const char* description() {
    if constexpr (requires { M::description; })
      return M::description;
    else
      return "";
  }
  static constexpr int control_dim() {
    if constexpr (requires { M::control_dim; })
      return M::control_dim;
    else
      return 0;
  }
  static constexpr int param_count() {
    if constexpr (requires { M::param_count; })
      return M::param_count;
    else if constexpr (requires { M::params; })
      return static_cast<int>(sizeof(M::params) / sizeof(M::params[0]));
    else
      return 0;
  }
  static constexpr StateLayout layout() {
    if constexpr (requires { M::layout; })
      return M::layout;
    else
      return StateLayout::generic;
  }
  static std::span<const ParamSpec> params() {
    if constexpr (requires { M::params; }) {
      return {M::params, static_cast<std::size_t>(param_count())};
    } else {
      return {};
    }
  }
  static std::string state_name(int i) {
    if constexpr (requires { M::state_names[0]; }) return M::state_names[i];
    std::string s = "x";  // (built in two steps: GCC 12's -Wrestrict misfires on "x" + to_string)
    s += std::to_string(i);
    return s;
  }
  static std::string state_unit(int i) {
    if constexpr (requires { M::state_units[0]; }) return M::state_units[i];
    (void)i;
    return "";
  }
  static std::string control_name(int j) {
    if constexpr (requires { M::control_names[0]; }) return M::control_names[j];
    std::string s = "u";
    s += std::to_string(j);
    return s;
  }
  static std::string control_unit(int j) {
    if constexpr (requires { M::control_units[0]; }) return M::control_units[j];
    (void)j;
    return "";
  }
};

// The model's rhs in a derivative scalar, where an STM or STT run spends much of its time: one
// copy per instruction set with the model's code and the scalar arithmetic inlined into each
// (SENS_HOST_CLONES_FLAT, config.hpp), like the integrator's stage loops, so that dual and
// hyper-dual arithmetic runs at the machine's vector width. Only the widths a full sensitivity run
// of the model uses get the copies: Dual<W> and HyperDual<W> with W >= min(n + m, SENS_MAX_WIDTH),
// i.e. the states and controls (plus parameters in `wrt`), or a block of SENS_MAX_WIDTH of them.
// The narrower widths (the remainder block of a wide model), the complex step and HyperPair are
// called directly, like the double rhs: the copies triple the compile time of a model, and a
// model that sets `static constexpr bool host_clones = false;` has none. P is double or S.
template <class M, class S>
constexpr bool clone_model_rhs() {
  if constexpr (requires { M::host_clones; }) {
    if constexpr (!M::host_clones) return false;
  }
  constexpr int n = [] {
    if constexpr (ModelHasStateDim<M>)
      return static_cast<int>(M::state_dim);
    else
      return 1;
  }();
  constexpr int width = ScalarTraits<S>::width, nm = n + ModelTraits<M>::control_dim();
  constexpr bool family = !std::is_same_v<S, double> && !std::is_same_v<S, HyperPair> && width > 0;
  return family && width >= (nm < SENS_MAX_WIDTH ? nm : SENS_MAX_WIDTH);
}
template <class M, class S, class P>
SENS_HOST_CLONES_FLAT void model_rhs_cloned(double t, const S* x, const S* u, const P* p, S* dxdt) {
  M::template rhs<S>(t, x, u, p, dxdt);
}
template <class M, class S, class P>
inline void model_rhs(double t, const S* x, const S* u, const P* p, S* dxdt) {
  if constexpr (clone_model_rhs<M, S>())
    model_rhs_cloned<M, S, P>(t, x, u, p, dxdt);
  else
    M::template rhs<S>(t, x, u, p, dxdt);
}

// The model's double rhs with u and p bound, and the type-erased observer, as the integrator of
// erk.hpp takes them: both inline, so that the compiled state integration below has the
// model's code in its stage loop.
template <class M>
struct InlineModelRhs {
  const double* u;
  const double* p;
  void operator()(double t, const double* x, double* dxdt) const { M::template rhs<double>(t, x, u, p, dxdt); }
};
struct ErasedObserver {
  StepObserver obs;
  bool operator()(double t, double h, const double* x, const double* x_next) const {
    return obs.fn == nullptr || obs.fn(obs.ctx, t, h, x, x_next);
  }
};

// Dynamics::integrate_compiled of ModelDynamics<M>: erk::integrate of the method of opt for
// M::state_dim components, flattened (SENS_HOST_FLATTEN) so that the stages, the model's rhs,
// the error norm and the controller are one function with the dimension a constant. The same
// template as every other path, hence the same operations in the same order.
template <class M>
SENS_HOST_FLATTEN IntegrationStats compiled_state_integration(double t0, double tf, double* x, const double* u,
                                                              const double* p, const IntegratorOptions& opt,
                                                              StepObserver obs) {
  constexpr int n = M::state_dim;
  InlineModelRhs<M> f{u, p};
  ErasedObserver o{obs};
  return with_tableau(opt.method, [&](auto tab) {
    using T = decltype(tab);
    constexpr long size = erk::workspace_size<T>(n);
    if constexpr (size <= 1024) {  // on the stack up to 8 KiB
      double work[size];
      return erk::integrate<T>(f, n, n, t0, tf, x, opt, work, o);
    } else {
      std::vector<double> work(static_cast<std::size_t>(size));
      return erk::integrate<T>(f, n, n, t0, tf, x, opt, work.data(), o);
    }
  });
}

}  // namespace detail

// What a model struct must provide (see the top of this file).
template <class M>
concept Model = detail::ModelHasName<M> && detail::ModelHasStateDim<M> && detail::ModelHasRhs<M>;

template <class M>
class ModelDynamics final : public Dynamics {
  static_assert(detail::ModelHasName<M>,
                "a sens model needs a name: static constexpr const char* name = \"my_model\";");
  static_assert(detail::ModelHasStateDim<M>, "a sens model needs its dimension: static constexpr int state_dim = N;");
  static_assert(detail::ModelHasRhs<M>,
                "a sens model needs its right-hand side: template <class T> SENS_HD static void rhs(double t, const "
                "T* x, const T* u, const double* p, T* dxdt) (or template <class T, class P> with const P* p)");
  using traits = detail::ModelTraits<M>;

 public:
  static constexpr int n = [] {
    if constexpr (detail::ModelHasStateDim<M>)
      return static_cast<int>(M::state_dim);
    else
      return 1;
  }();
  static constexpr int m = traits::control_dim();
  static constexpr int q = traits::param_count();
  static_assert(n >= 1, "a sens model needs at least one state component (state_dim >= 1)");
  static_assert(m >= 0, "control_dim must not be negative");
  static_assert(q >= 0, "param_count must not be negative");

  // `source` is the model header's text and `type_name` its qualified C++ name, for NVRTC.
  explicit ModelDynamics(std::string_view source = {}, std::string_view type_name = {})
      : m_source(source), m_type_name(type_name) {}

  std::string_view name() const override {
    if constexpr (detail::ModelHasName<M>)
      return M::name;
    else
      return "";
  }
  int state_dim() const override { return n; }
  int control_dim() const override { return m; }
  StateLayout layout() const override { return traits::layout(); }
  std::string state_name(int i) const override { return traits::state_name(i); }
  std::string state_unit(int i) const override { return traits::state_unit(i); }
  std::string control_name(int j) const override { return traits::control_name(j); }
  std::string control_unit(int j) const override { return traits::control_unit(j); }
  std::span<const ParamSpec> parameter_specs() const override { return traits::params(); }
  std::string_view device_source() const override { return m_source; }
  std::string_view device_type_name() const override { return m_type_name; }

#define SENS_DEFINE_RHS(S)                                                              \
  void rhs(double t, const S* x, const S* u, const double* p, S* dxdt) const override { \
    if constexpr (detail::ModelHasRhs<M>) detail::model_rhs<M, S>(t, x, u, p, dxdt);    \
  }
  SENS_FOR_EACH_SCALAR(SENS_DEFINE_RHS)
#undef SENS_DEFINE_RHS

  bool integrate_compiled(double t0, double tf, double* x, const double* u, const double* p,
                          const IntegratorOptions& opt, StepObserver obs, IntegrationStats& stats) const override {
    if constexpr (detail::ModelHasRhs<M> && detail::ModelHasStateDim<M>) {
      stats = detail::compiled_state_integration<M>(t0, tf, x, u, p, opt, obs);
      return true;
    } else {
      return Dynamics::integrate_compiled(t0, tf, x, u, p, opt, obs, stats);
    }
  }

  bool parameter_derivatives() const override { return detail::ModelTakesScalarParameters<M, Dual<1>>; }
#define SENS_DEFINE_RHS_P(S)                                                       \
  void rhs(double t, const S* x, const S* u, const S* p, S* dxdt) const override { \
    if constexpr (detail::ModelTakesScalarParameters<M, S>) {                      \
      detail::model_rhs<M, S>(t, x, u, p, dxdt);                                   \
    } else if constexpr (detail::ModelHasRhs<M>) {                                 \
      std::array<double, (q > 0 ? q : 1)> pv;                                      \
      pv.fill(0.0);                                                                \
      for (int i = 0; i < q; ++i) pv[i] = value(p[i]);                             \
      detail::model_rhs<M, S>(t, x, u, pv.data(), dxdt);                           \
    }                                                                              \
  }
  SENS_FOR_EACH_DERIVATIVE_SCALAR(SENS_DEFINE_RHS_P)
#undef SENS_DEFINE_RHS_P

  int output_dim() const override {
    if constexpr (detail::ModelWithOutputs<M>)
      return M::output_dim;
    else
      return 0;
  }
  std::span<const char* const> output_names() const override {
    if constexpr (detail::ModelWithOutputs<M>) {
      return {M::output_names, static_cast<std::size_t>(M::output_dim)};
    } else {
      return {};
    }
  }
#define SENS_DEFINE_OUTPUTS(S)                                                           \
  void outputs(double t, const S* x, const S* u, const double* p, S* y) const override { \
    if constexpr (detail::ModelWithOutputs<M>) {                                         \
      M::template outputs<S>(t, x, u, p, y);                                             \
    } else {                                                                             \
      (void)t;                                                                           \
      (void)x;                                                                           \
      (void)u;                                                                           \
      (void)p;                                                                           \
      (void)y;                                                                           \
    }                                                                                    \
  }
  SENS_FOR_EACH_SCALAR(SENS_DEFINE_OUTPUTS)
#undef SENS_DEFINE_OUTPUTS

 private:
  std::string_view m_source;
  std::string_view m_type_name;
};

SENS_END_NAMESPACE
