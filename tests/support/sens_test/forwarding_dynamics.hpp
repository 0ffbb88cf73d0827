// A Dynamics that forwards every call to another one, for tests that need a model with one thing
// changed (its device source, say) or watched (how often its rhs is evaluated) without compiling a
// model of their own: derive, and override what differs. It has no compiled state integration
// (integrate_compiled is the default, false), so every rhs evaluation goes through rhs().
#pragma once

#include <atomic>
#include <memory>
#include <sens/dynamics.hpp>
#include <string>
#include <string_view>

namespace sens_test {

class ForwardingDynamics : public sens::Dynamics {
 public:
  explicit ForwardingDynamics(std::shared_ptr<const sens::Dynamics> inner);
  ~ForwardingDynamics() override;

  [[nodiscard]] const sens::Dynamics& inner() const { return *m_inner; }

  std::string_view name() const override;
  int state_dim() const override;
  int control_dim() const override;
  sens::StateLayout layout() const override;
  std::string state_name(int i) const override;
  std::string state_unit(int i) const override;
  std::string control_name(int j) const override;
  std::string control_unit(int j) const override;
  std::span<const sens::ParamSpec> parameter_specs() const override;
  std::string_view device_source() const override;
  std::string_view device_type_name() const override;
  bool parameter_derivatives() const override;
  int output_dim() const override;
  std::span<const char* const> output_names() const override;

#define SENS_TEST_FORWARD_RHS(S) void rhs(double t, const S* x, const S* u, const double* p, S* dxdt) const override;
  SENS_FOR_EACH_SCALAR(SENS_TEST_FORWARD_RHS)
#undef SENS_TEST_FORWARD_RHS
#define SENS_TEST_FORWARD_RHS_P(S) void rhs(double t, const S* x, const S* u, const S* p, S* dxdt) const override;
  SENS_FOR_EACH_DERIVATIVE_SCALAR(SENS_TEST_FORWARD_RHS_P)
#undef SENS_TEST_FORWARD_RHS_P
#define SENS_TEST_FORWARD_OUTPUTS(S) \
  void outputs(double t, const S* x, const S* u, const double* p, S* y) const override;
  SENS_FOR_EACH_SCALAR(SENS_TEST_FORWARD_OUTPUTS)
#undef SENS_TEST_FORWARD_OUTPUTS

 protected:
  // Called before every rhs evaluation, in any scalar, from any thread.
  virtual void on_rhs() const {}

 private:
  std::shared_ptr<const sens::Dynamics> m_inner;
};

// Counts the evaluations of the model's right-hand side, in every scalar and every thread.
class CountingDynamics final : public ForwardingDynamics {
 public:
  using ForwardingDynamics::ForwardingDynamics;
  [[nodiscard]] long evaluations() const { return m_count.load(); }
  void reset() { m_count.store(0); }

 protected:
  void on_rhs() const override { m_count.fetch_add(1, std::memory_order_relaxed); }

 private:
  mutable std::atomic<long> m_count{0};
};

// The same model with another device source and type name (what NVRTC compiles).
class ResourcedDynamics final : public ForwardingDynamics {
 public:
  ResourcedDynamics(std::shared_ptr<const sens::Dynamics> inner, std::string source, std::string type_name);
  std::string_view device_source() const override { return m_source; }
  std::string_view device_type_name() const override { return m_type; }

 private:
  std::string m_source, m_type;
};

}  // namespace sens_test
