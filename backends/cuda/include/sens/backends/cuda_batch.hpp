// sens backend `cuda`: the host side of the GPU batch (SensitivityBackend::run_batch),
// everything that needs no device: which batches the GPU takes, how they are cut into chunks, the
// rows as the kernel reads them, and the Results from what it writes. No CUDA type here; the
// device part is in src/batch_run.cpp, the kernel in kernels/batch_kernel.hpp and batch.cuh.
#pragma once

#include <cstddef>
#include <sens/dynamics.hpp>
#include <sens/integrator/options.hpp>
#include <sens/problem.hpp>
#include <span>
#include <string>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::cuda::batch {

// Why the GPU batch does not take these (checked and resolved) rows, or an empty string when it
// does. It takes a batch of one order (1 or 2) whose rows all have the same backend options and
// none of Problem::times, Problem::wrt or Problem::record_mesh, for a model with device source of
// extended width 1..SENS_MAX_WIDTH, with integrator options the host driver accepts (what it
// refuses, the CPU path refuses with its own message).
[[nodiscard]] std::string ineligible(const Dynamics& d, std::span<const Problem> rows);

// Doubles of one input row (x0, u, parameters, t0, tf) and of one row's result (the n final
// scalars, flat: Dual<w> or HyperDual<w>).
[[nodiscard]] int row_doubles(const Dynamics& d);
[[nodiscard]] int out_doubles(const Dynamics& d, int order);
// Device bytes per row: input row, integrator options, result, statistics.
[[nodiscard]] std::size_t bytes_per_row(const Dynamics& d, int order);

// Rows per chunk: `asked` when > 0, else 16 resident threads' worth (so the persistent kernel's
// tail is a small part of a chunk); at most what `budget` bytes hold (at least one row), at most
// `total`.
[[nodiscard]] long long chunk_rows(long long total, long long resident_threads, std::size_t bytes_per_row,
                                   std::size_t budget, long long asked);

// The chunks of a batch of `total` rows, `per_chunk` rows each (the last one shorter): (first,
// count) in row order. Chunk c runs on slot c % slots; its results are collected before chunk
// c + slots reuses the slot, and the last `slots` chunks after the loop.
struct Chunk {
  long long first = 0, count = 0;
};
[[nodiscard]] std::vector<Chunk> chunks(long long total, long long per_chunk);

// Rows [first, first + count) of `rows` into the kernel's input: row_doubles(d) doubles per row in
// `out_rows`, and one IntegratorOptions each in `out_options`.
void pack_rows(const Dynamics& d, std::span<const Problem> rows, std::size_t first, std::size_t count, double* out_rows,
               IntegratorOptions* out_options);

// The Result of a row from the kernel's output: `flat` holds out_doubles(d, p.order) doubles,
// `stats` the integration's outcome. The arrays as the CPU's `dual` (order 1) / `hyperdual`
// (order 2) fill them, with the same seeding and scatter (also the partial result of a failed row);
// a failed row's message is "cuda: " and the failure in words (describe_failure).
[[nodiscard]] Result assemble(const Dynamics& d, const Problem& p, const double* flat, const IntegrationStats& stats);

}  // namespace backends::cuda::batch
SENS_END_NAMESPACE
