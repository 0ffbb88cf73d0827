// sens: the one exception type of the engine.
//
// Two error channels, as in Eigen: programmer misuse inside the library is an assertion; anything a
// user can cause (bad input, a plugin that does not load, an integration that fails, a missing GPU)
// is a sens::Error whose message names the offending value and what was expected. Its key function
// is defined in libsens_core, so its type_info is unique and an Error thrown inside a plugin is
// caught as an Error by the host.
#pragma once

#include <sens/config.hpp>
#include <sens/integrator/options.hpp>
#include <stdexcept>
#include <string>

SENS_BEGIN_NAMESPACE

enum class ErrorKind {
  invalid_input,  // a value outside its accepted range or of the wrong shape
  not_found,      // an unknown model, backend, parameter or option
  plugin,         // a plugin file that cannot be loaded or is not a sens plugin of this ABI
  unsupported,    // a valid request this backend cannot serve (order, controls, ...)
  integration,    // the integrator stopped: step-size underflow, too many steps, non-finite values
  device,         // no CUDA device or driver, a CUDA or NVRTC failure, out of device memory
  cancelled,      // the caller stopped the propagation (Monitor::progress returned false)
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message);
  ~Error() override;
  [[nodiscard]] ErrorKind kind() const noexcept { return m_kind; }

 private:
  ErrorKind m_kind;
};

// A numerical outcome of an integration (step-size underflow, too many steps, non-finite values,
// a cancellation), as the backends throw it: sens::propagate turns it into Result::status, with the
// partial result where the backend has one. Its kind is integration (cancelled for a cancellation).
class IntegrationError final : public Error {
 public:
  IntegrationError(IntegrationStatus status, double t_end, const std::string& message);
  ~IntegrationError() override;
  [[nodiscard]] IntegrationStatus status() const noexcept { return m_status; }
  [[nodiscard]] double t_end() const noexcept { return m_t_end; }

 private:
  IntegrationStatus m_status;
  double m_t_end;
};

[[nodiscard]] const char* to_string(ErrorKind kind) noexcept;
// "success", "step-size underflow", "too many steps", "non-finite", "cancelled".
[[nodiscard]] const char* to_string(IntegrationStatus status) noexcept;

SENS_END_NAMESPACE
