// sens: the engine's entry point: validate, propagate, time.
#pragma once

#include <sens/backend.hpp>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE

// Checks the problem against the dynamics and the backend (sizes, finiteness, parameter values and
// ranges, tolerances, order) and throws an Error naming the bad value and the expected range.
void validate(const Dynamics& dynamics, const SensitivityBackend& backend, const Problem& problem);

// validate(), then the backend's method with the parameters resolved (the model's defaults for an
// empty Problem::params), then checks of what it returned: the sizes its dimension and order
// imply (a broken backend is an Error(plugin)), and finite values everywhere. Bad input throws;
// a numerical failure (step-size underflow, too many steps, a non-finite value, a cancellation)
// comes back in Result::status with its message and the partial result (see Result).
// Result::seconds is the wall time of the propagation alone.
// Safe to call from several threads at once with one dynamics and one backend object.
[[nodiscard]] Result propagate(const Dynamics& dynamics, const SensitivityBackend& backend, const Problem& problem);

SENS_END_NAMESPACE
