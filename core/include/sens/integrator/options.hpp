// sens: what the adaptive integrator is asked (IntegratorOptions) and what it reports
// (IntegrationStats). NVRTC-safe: no standard header, so the same structs serve the host driver
// and device code.
#pragma once

#include <sens/config.hpp>

SENS_BEGIN_NAMESPACE

// The integration method: an embedded Runge-Kutta pair (its tableau is the template parameter T of
// erk.hpp; sens/integrator/methods.hpp has the names and the run-time dispatch).
enum class Method {
  rk87,      // Prince-Dormand RK8(7)13M, 13 stages (rk87_tableau.hpp): the seed's, the default
  verner98,  // Verner's "most efficient" 9(8) pair, 16 stages (verner98_tableau.hpp)
};

// Options of the adaptive driver. Defaults are those of the GPU paper's runs (Arora, Russell and
// Vuduc: unitless tolerance 1e-14).
struct IntegratorOptions {
  double rtol = 1e-14;          // relative tolerance (> 0)
  double atol = 1e-14;          // absolute tolerance (> 0)
  long max_steps = 50'000'000;  // limit on accepted + rejected steps
  double min_step = 0.0;        // absolute floor on |h|; 0 means only the rounding floor 16 eps |t|
  double initial_step = 0.0;    // |h| of the first try; 0: Hairer's starting-step heuristic
  double max_step = 0.0;        // cap on |h|; 0 means unlimited
  double safety = 0.9;          // in (0, 1]
  double fac_min = 0.2;         // in (0, 1]: strongest shrink per step
  double fac_max = 5.0;         // >= 1: strongest growth per step
  // Compensated (Kahan) summation of the update x + h sum b_i k_i, in every part of the scalar
  // (stepper.hpp, compensated_update): the rounding of each step's update no longer
  // accumulates. false: the plain update (kept to measure what the compensation buys).
  bool compensated = true;
  Method method = Method::rk87;  // the Runge-Kutta pair
};

enum class IntegrationStatus {
  success,
  step_size_underflow,
  too_many_steps,
  non_finite,
  cancelled,  // the caller's observer asked to stop (t_end: where it stopped)
};

struct IntegrationStats {
  IntegrationStatus status = IntegrationStatus::success;
  long steps = 0;  // accepted steps
  long rejected_steps = 0;
  long rhs_evaluations = 0;
  double t_end = 0.0;      // where it stopped (tf on success)
  double last_step = 0.0;  // signed size of the last accepted step (0 if none)
};

SENS_END_NAMESPACE
