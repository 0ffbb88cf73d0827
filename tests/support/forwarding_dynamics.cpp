#include "sens_test/forwarding_dynamics.hpp"

#include <utility>

namespace sens_test {

ForwardingDynamics::ForwardingDynamics(std::shared_ptr<const sens::Dynamics> inner) : m_inner(std::move(inner)) {}
ForwardingDynamics::~ForwardingDynamics() = default;

std::string_view ForwardingDynamics::name() const { return m_inner->name(); }
int ForwardingDynamics::state_dim() const { return m_inner->state_dim(); }
int ForwardingDynamics::control_dim() const { return m_inner->control_dim(); }
sens::StateLayout ForwardingDynamics::layout() const { return m_inner->layout(); }
std::string ForwardingDynamics::state_name(int i) const { return m_inner->state_name(i); }
std::string ForwardingDynamics::state_unit(int i) const { return m_inner->state_unit(i); }
std::string ForwardingDynamics::control_name(int j) const { return m_inner->control_name(j); }
std::string ForwardingDynamics::control_unit(int j) const { return m_inner->control_unit(j); }
std::span<const sens::ParamSpec> ForwardingDynamics::parameter_specs() const { return m_inner->parameter_specs(); }
std::string_view ForwardingDynamics::device_source() const { return m_inner->device_source(); }
std::string_view ForwardingDynamics::device_type_name() const { return m_inner->device_type_name(); }
bool ForwardingDynamics::parameter_derivatives() const { return m_inner->parameter_derivatives(); }
int ForwardingDynamics::output_dim() const { return m_inner->output_dim(); }
std::span<const char* const> ForwardingDynamics::output_names() const { return m_inner->output_names(); }

#define SENS_TEST_FORWARD_RHS(S)                                                                   \
  void ForwardingDynamics::rhs(double t, const S* x, const S* u, const double* p, S* dxdt) const { \
    on_rhs();                                                                                      \
    m_inner->rhs(t, x, u, p, dxdt);                                                                \
  }
SENS_FOR_EACH_SCALAR(SENS_TEST_FORWARD_RHS)
#undef SENS_TEST_FORWARD_RHS
#define SENS_TEST_FORWARD_RHS_P(S)                                                            \
  void ForwardingDynamics::rhs(double t, const S* x, const S* u, const S* p, S* dxdt) const { \
    on_rhs();                                                                                 \
    m_inner->rhs(t, x, u, p, dxdt);                                                           \
  }
SENS_FOR_EACH_DERIVATIVE_SCALAR(SENS_TEST_FORWARD_RHS_P)
#undef SENS_TEST_FORWARD_RHS_P
#define SENS_TEST_FORWARD_OUTPUTS(S)                                                                \
  void ForwardingDynamics::outputs(double t, const S* x, const S* u, const double* p, S* y) const { \
    m_inner->outputs(t, x, u, p, y);                                                                \
  }
SENS_FOR_EACH_SCALAR(SENS_TEST_FORWARD_OUTPUTS)
#undef SENS_TEST_FORWARD_OUTPUTS

ResourcedDynamics::ResourcedDynamics(std::shared_ptr<const sens::Dynamics> inner, std::string source,
                                     std::string type_name)
    : ForwardingDynamics(std::move(inner)), m_source(std::move(source)), m_type(std::move(type_name)) {}

}  // namespace sens_test
