// sens backend `complex-step`: the complex-step derivative of the whole propagation.
//
// For an analytic map F, F(z + i h e_j) = F(z) + i h dF/dz_j - h^2/2 ... so
//   dF/dz_j = Im F(z + i h e_j) / h + O(h^2)
// with no subtractive cancellation: h can be tiny (default 1e-30) and the result is accurate to
// rounding. One propagation in std::complex<double> per component of z = (x0, u); the step
// control sees the real parts only, so every run takes the nominal mesh. Order 1 only. Models
// must be analytic in their state (no abs() of state-dependent values).
#pragma once

#include <memory>
#include <sens/backend.hpp>

SENS_BEGIN_NAMESPACE
namespace backends::complex_step {

inline constexpr const char* name = "complex-step";
inline constexpr const char* description =
    "complex-step derivatives of the whole propagation, one std::complex<double> run per input (first order)";
[[nodiscard]] std::unique_ptr<SensitivityBackend> create();

}  // namespace backends::complex_step
SENS_END_NAMESPACE
