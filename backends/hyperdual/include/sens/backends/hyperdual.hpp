// sens backend `hyperdual`: exact first and second derivatives of the whole propagation.
//
// mode=vector (default): the initial state and controls are vector hyper-dual numbers
//   HyperDual<n + m> (value, gradient, packed Hessian), seeded with the identity; one propagation
//   gives xf, the STM, dxf/du and the full STT.
// mode=pairs: the four-part hyper-dual number of the dual-number paper,
//   x = a + b eps1 + c eps2 + d eps1 eps2. One propagation per index pair (j, k), j <= k, with
//   eps1 seeded on x0_j and eps2 on x0_k gives d xf/dx0_j, d xf/dx0_k and d2 xf/dx0_j dx0_k; the
//   n(n+1)/2 runs fill the symmetric STT (and the diagonal runs the STM; one more run per control
//   gives dxf/du).
// Both take the step sizes from the real parts, i.e. the mesh of the state-only run, so they
// differentiate the same discrete map as `variational` and `dual`, and agree with each other to
// rounding.
#pragma once

#include <memory>
#include <sens/backend.hpp>
#include <string_view>

SENS_BEGIN_NAMESPACE
namespace backends::hyperdual {

inline constexpr const char* name = "hyperdual";
inline constexpr const char* description =
    "hyper-dual numbers through the whole propagation (exact STM and STT; mode=vector|pairs)";
[[nodiscard]] std::unique_ptr<SensitivityBackend> create();

// The propagation itself (orders 1 and 2, the problem checked and resolved as for run()), its
// messages naming `backend`: what `hyperdual` runs (pairs: mode=pairs), and what `variational`
// with rhs=directional runs at order 2 (one compiled copy of the HyperDual<w> propagation).
[[nodiscard]] Result propagate_in_hyperduals(std::string_view backend, const Dynamics& d, const Problem& p,
                                             bool pairs = false);

}  // namespace backends::hyperdual
SENS_END_NAMESPACE
