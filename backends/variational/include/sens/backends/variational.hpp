// sens backend `variational`: the CPU reference of the GPU paper (Arora, Russell, Vuduc).
//
// Integrates the state together with its variational equations, seed Eq. 2 and 3,
//   dPhi/dt = f_x Phi,                    Phi(t0) = I,
//   dPsi/dt = f_x Psi + Phi^T f_xx Phi,   Psi(t0) = 0,
// as one augmented ODE with the adaptive integrator (either method), step-size control on the state
// only, so its mesh is the mesh of the state-only run.
//
// For a model with m controls held constant, z = (x0, u) and Phi is n x (n + m); the extra
// columns are dxf/du (the controls enter f through f_u, i.e. dPhi_u/dt = f_x Phi_u + f_u).
//
// Option rhs (how the right-hand side of Eq. 2-3 is evaluated, both from the model's one source):
//   explicit (default): f_z and f_zz are formed at every evaluation (diff/pointwise.hpp: one
//     dual / hyper-dual evaluation of f at the point, identity-seeded) and Eq. 2-3 are evaluated
//     as matrix products on the flat augmented state, integrated in plain doubles. The STM and
//     STT are carried as ordinary components of the ODE, so this path shares with `dual`,
//     `hyperdual`, `parallel` and `cuda` only the scalar derivative rules of the pointwise f_z,
//     f_zz (tested against independent references in tests/core), not the propagation of the
//     derivative parts through the integrator: it is the independent reference of
//     `sens validate`. Its STT is integrated in its symmetric half (Psi_ijk = Psi_ikj):
//     n w (w + 1) / 2 components.
//   directional: f is evaluated once at a dual (order 1) or hyper-dual (order 2) point seeded with
//     (x, Phi, Psi); its derivative parts are exactly f_x Phi and f_x Psi + f_xx[Phi, Phi], without
//     forming f_xx or the O(n^5) contraction. Component i of the augmented state is then one
//     scalar (x_i, Phi_i., Psi_i..) and the RK combination, linear with real weights, acts on it as
//     on the flat augmented ODE: this IS the propagation in Dual<w> / HyperDual<w> that `dual` and
//     `hyperdual` run, through the same code (backend_support.hpp, PropagationMap), so the three
//     agree bit for bit by construction. Faster.
#pragma once

#include <memory>
#include <sens/backend.hpp>

SENS_BEGIN_NAMESPACE
namespace backends::variational {

inline constexpr const char* name = "variational";
inline constexpr const char* description =
    "state + variational equations (GPU paper Eq. 2-3) integrated together, f_z and f_zz contracted explicitly (the "
    "CPU reference)";
[[nodiscard]] std::unique_ptr<SensitivityBackend> create();

}  // namespace backends::variational
SENS_END_NAMESPACE
