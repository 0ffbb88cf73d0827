// sens: the model adapter. Turns one templated model struct (see model.hpp) into the abstract
// Dynamics for every scalar of the closed family, from that single source.
#pragma once

#include <array>
#include <concepts>
#include <sens/dynamics.hpp>
#include <span>
#include <string_view>

SENS_BEGIN_NAMESPACE

namespace detail {
template <class M>
concept ModelConcept = requires {
  { M::name } -> std::convertible_to<const char*>;
  { M::description } -> std::convertible_to<const char*>;
  { M::state_dim } -> std::convertible_to<int>;
  { M::control_dim } -> std::convertible_to<int>;
  { M::param_count } -> std::convertible_to<int>;
  M::params;
  { M::layout } -> std::convertible_to<StateLayout>;
};
template <class M>
concept ModelWithOutputs = requires {
  { M::output_dim } -> std::convertible_to<int>;
  M::output_names;
};
}  // namespace detail

template <class M>
requires detail::ModelConcept<M>
class ModelDynamics final : public Dynamics {
  static_assert(M::state_dim >= 1, "a model needs at least one state component");
  static_assert(M::control_dim >= 0, "control_dim must not be negative");

 public:
  // `source` is the model header's text and `type_name` its qualified C++ name, for NVRTC.
  explicit ModelDynamics(std::string_view source = {}, std::string_view type_name = {})
      : m_source(source), m_type_name(type_name) {}

  std::string_view name() const override { return M::name; }
  int state_dim() const override { return M::state_dim; }
  int control_dim() const override { return M::control_dim; }
  StateLayout layout() const override { return M::layout; }
  std::span<const ParamSpec> parameter_specs() const override {
    if constexpr (M::param_count > 0) {
      return {M::params, static_cast<std::size_t>(M::param_count)};
    } else {
      return {};
    }
  }
  std::string_view device_source() const override { return m_source; }
  std::string_view device_type_name() const override { return m_type_name; }

#define SENS_DEFINE_RHS(S)                                                              \
  void rhs(double t, const S* x, const S* u, const double* p, S* dxdt) const override { \
    M::template rhs<S>(t, x, u, p, dxdt);                                               \
  }
  SENS_FOR_EACH_SCALAR(SENS_DEFINE_RHS)
#undef SENS_DEFINE_RHS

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
