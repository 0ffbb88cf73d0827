#include <sens/error.hpp>

SENS_BEGIN_NAMESPACE

Error::Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), m_kind(kind) {}
Error::~Error() = default;

IntegrationError::IntegrationError(IntegrationStatus status, double t_end, const std::string& message)
    : Error(status == IntegrationStatus::cancelled ? ErrorKind::cancelled : ErrorKind::integration, message),
      m_status(status),
      m_t_end(t_end) {}
IntegrationError::~IntegrationError() = default;

const char* to_string(IntegrationStatus status) noexcept {
  switch (status) {
    case IntegrationStatus::success:
      return "success";
    case IntegrationStatus::step_size_underflow:
      return "step-size underflow";
    case IntegrationStatus::too_many_steps:
      return "too many steps";
    case IntegrationStatus::non_finite:
      return "non-finite";
    case IntegrationStatus::cancelled:
      return "cancelled";
  }
  return "unknown";
}

const char* to_string(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::invalid_input:
      return "invalid input";
    case ErrorKind::not_found:
      return "not found";
    case ErrorKind::plugin:
      return "plugin error";
    case ErrorKind::unsupported:
      return "unsupported";
    case ErrorKind::integration:
      return "integration failed";
    case ErrorKind::device:
      return "device error";
    case ErrorKind::cancelled:
      return "cancelled";
  }
  return "error";
}

SENS_END_NAMESPACE
