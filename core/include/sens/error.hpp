// sens: the one exception type of the engine.
//
// Two error channels, as in Eigen: programmer misuse inside the library is an assertion; anything a
// user can cause (bad input, a plugin that does not load, an integration that fails, a missing GPU)
// is a sens::Error whose message names the offending value and what was expected. Its key function
// is defined in libsens_core, so its type_info is unique and an Error thrown inside a plugin is
// caught as an Error by the host.
#pragma once

#include <sens/config.hpp>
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

[[nodiscard]] const char* to_string(ErrorKind kind) noexcept;

SENS_END_NAMESPACE
