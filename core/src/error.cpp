#include <sens/error.hpp>

SENS_BEGIN_NAMESPACE

Error::Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), m_kind(kind) {}
Error::~Error() = default;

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
