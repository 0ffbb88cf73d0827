// sens: many propagations at once: a span of problems in, the results in the same
// order out, over a pool of CPU threads or, for a backend that has one, its own batch method (the
// `cuda` backend runs one trajectory per GPU thread).
#pragma once

#include <cstddef>
#include <functional>
#include <sens/backend.hpp>
#include <sens/dynamics.hpp>
#include <sens/problem.hpp>
#include <span>
#include <vector>

SENS_BEGIN_NAMESPACE

struct BatchOptions {
  int threads = 0;  // CPU threads; 0: std::thread::hardware_concurrency()
  // Called now and then from the calling thread with the number of problems finished so far;
  // returning false cancels: the problems not yet started come back with status cancelled.
  std::function<bool(std::size_t done, std::size_t total)> progress;
};

// Checks every problem first (sens::validate), and throws an Error naming the row (its index in
// `problems`) and the bad value before any work; then propagates them all and returns one Result
// per problem, in order. A numerical failure in one row (step-size underflow, a non-finite value)
// is that row's Result::status and message and does not stop the others. One dynamics and one
// backend object serve every thread. Problem::monitor must be null (progress is per batch).
[[nodiscard]] std::vector<Result> propagate_batch(const Dynamics& dynamics, const SensitivityBackend& backend,
                                                  std::span<const Problem> problems, const BatchOptions& options = {});

SENS_END_NAMESPACE
