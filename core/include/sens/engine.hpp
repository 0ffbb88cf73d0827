// sens: the engine's entry point: validate, propagate, time.
#pragma once

#include <sens/backend.hpp>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE

// Checks the problem against the dynamics (sizes, finiteness, tolerances, order) and throws an
// Error naming the bad value and the expected range.
void validate(const Dynamics& dynamics, const SensitivityBackend& backend, const Problem& problem);

// validate(), then backend.propagate(), with Result::seconds set to the wall time of the
// propagation alone.
[[nodiscard]] Result propagate(const Dynamics& dynamics, const SensitivityBackend& backend, const Problem& problem);

// Integration failures as words, e.g. "step-size underflow at t = 1.2345 s".
[[nodiscard]] std::string describe_failure(const IntegrationStats& stats, double t0, double tf);

SENS_END_NAMESPACE
