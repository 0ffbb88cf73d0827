// rk4: a backend written as a user outside the sens tree writes one, built by the SDK test
// against the installed package (sens_add_backend_plugin): the classical fixed-step Runge-Kutta
// method of order 4, the state only (order 0). Option `steps`: the number of equal steps.
#pragma once

#include <memory>
#include <sens/backend.hpp>

namespace sdk_test::rk4 {

inline constexpr const char* name = "rk4";
inline constexpr const char* description = "classical Runge-Kutta 4 in equal steps, the state only (SDK test)";
[[nodiscard]] std::unique_ptr<sens::SensitivityBackend> create();

}  // namespace sdk_test::rk4
