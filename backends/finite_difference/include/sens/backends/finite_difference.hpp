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
// Default step (step=auto), per input z_j: the classical rule h = eps^(1/p) (first) and
// eps^(1/(p+1)) (second derivatives) times max(|z_j|, 1) balances truncation and rounding when
// the derivatives of every order are of similar size, which a long propagation is far from: the
// map's nonlinearity scale shrinks with the propagation's length (over the seed orbit's 49
// revolutions the best CD5 step is ~250 times smaller, and the rule gave a 16 % STM error). So the
// rule is only where a search starts: column j is estimated at 9 steps h0 10^(-k/2) and the
// estimate that agrees best with its neighbours is kept (diff::central_jacobian_search; 9 times
// the first-derivative runs); the second derivatives use that step times the classical ratio
// eps^(1/(p+1)) / eps^(1/p). The chosen steps are listed in the result's diagnostics. step=H
// fixes h_j = H max(|z_j|, 1) for every input instead.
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
