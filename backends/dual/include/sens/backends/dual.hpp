// sens backend `dual`: forward-mode automatic differentiation of the whole propagation.
//
// The initial state (and the controls) are dual numbers seeded with the identity, one direction
// per component, z = (x0, u); the integrator's own arithmetic and the model's right-hand side are
// then carried out in Dual<n + m>. The step size is computed from real parts only, so the result
// is the exact derivative of the same discrete map (the same mesh) that `variational` integrates:
// the dual parts of xf are dxf/dx0 and dxf/du, exact to rounding (the dual-number paper's
// "dual step", with no step size to choose).
#pragma once

#include <memory>
#include <sens/backend.hpp>
#include <string_view>

SENS_BEGIN_NAMESPACE
namespace backends::dual {

inline constexpr const char* name = "dual";
inline constexpr const char* description =
    "forward-mode dual numbers through the whole propagation (exact STM and dxf/du)";
[[nodiscard]] std::unique_ptr<SensitivityBackend> create();

// The propagation itself (order 1, the problem checked and resolved as for run()), its messages
// naming `backend`: what `dual` runs, and what `variational` with rhs=directional runs at order 1
// (one compiled copy of the Dual<w> propagation for both).
[[nodiscard]] Result propagate_in_duals(std::string_view backend, const Dynamics& d, const Problem& p);

}  // namespace backends::dual
SENS_END_NAMESPACE
