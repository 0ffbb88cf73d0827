// sens backend `finite-difference`: central differences of the whole propagation.
//
// The dual-number paper's CD3, CD5 and CD7 schemes (option stencil = 3, 5, 7). Perturbing
// z_j = (x0, u)_j by s h_j, s in {-3..3}, with the relative step h_j = step * max(|z_j|, 1):
//   first derivatives  (CDp, error O(h^(p-1)))
//     CD3: ( f1 - f-1 ) / 2h
//     CD5: ( -f2 + 8 f1 - 8 f-1 + f-2 ) / 12h
//     CD7: ( f3 - 9 f2 + 45 f1 - 45 f-1 + 9 f-2 - f-3 ) / 60h
//   pure second derivatives
//     CD3: ( f1 - 2 f0 + f-1 ) / h^2
//     CD5: ( -f2 + 16 f1 - 30 f0 + 16 f-1 - f-2 ) / 12h^2
//     CD7: ( 2 f3 - 27 f2 + 270 f1 - 490 f0 + 270 f-1 - 27 f-2 + 2 f-3 ) / 180h^2
//   mixed second derivatives: the first-derivative stencil applied in j and in k (a tensor
//     product stencil, (p-1)^2 runs per pair).
// Default step: the one that balances truncation and rounding in double precision. A p-point
// stencil has truncation error O(h^(p-1)); rounding contributes eps/h to a first and eps/h^2 to
// a second derivative, so the best steps are h = eps^(1/p) and eps^(1/(p+1)), eps = 2^-52
// (CD3: 6.1e-6 and 1.2e-4, CD5: 7.4e-4 and 2.5e-3, CD7: 5.8e-3 and 1.1e-2).
// mesh=frozen (default): the perturbed runs replay the nominal run's mesh (t_j, h_j), so they
// difference the same discrete map the exact backends differentiate; mesh=adaptive re-runs the
// step control for every perturbed run (differencing the adaptive map, with its noise).
#pragma once

#include <memory>
#include <sens/backend.hpp>

SENS_BEGIN_NAMESPACE
namespace backends::finite_difference {

inline constexpr const char* name = "finite-difference";
inline constexpr const char* description =
    "central differences CD3/CD5/CD7 of the whole propagation (frozen or adaptive mesh)";
[[nodiscard]] std::unique_ptr<SensitivityBackend> create();

}  // namespace backends::finite_difference
SENS_END_NAMESPACE
