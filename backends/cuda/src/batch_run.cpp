#include "batch_run.hpp"

#include <cuda_runtime_api.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <sens/backends/cuda_batch.hpp>
#include <sens/error.hpp>
#include <sens/integrator/methods.hpp>
#include <thread>

#include "batch_kernel.hpp"
#include "buffers.hpp"
#include "cuda_error.hpp"
#include "device_state.hpp"
#include "group_kernel.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

namespace {

using cuda_kernels::BatchArgs;

double elapsed_ms(const Event& a, const Event& b) {
  float v = 0.0f;
  return cudaEventElapsedTime(&v, a.get(), b.get()) == cudaSuccess ? static_cast<double>(v) : 0.0;
}

// fn(k) for k in [0, count), over the host's threads (the calling one included).
template <class F>
void parallel_rows(long long count, F&& fn) {
  const long long hw = std::max(1u, std::thread::hardware_concurrency());
  const long long threads = std::min(hw, std::max(1LL, count / 512));
  if (threads <= 1) {
    for (long long k = 0; k < count; ++k) fn(k);
    return;
  }
  std::vector<std::jthread> pool;
  pool.reserve(static_cast<std::size_t>(threads - 1));
  const long long per = (count + threads - 1) / threads;
  for (long long t = 1; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (long long k = t * per; k < std::min(count, (t + 1) * per); ++k) fn(k);
    });
  for (long long k = 0; k < std::min(count, per); ++k) fn(k);
}

}  // namespace

void run_batch_on_device(const Dynamics& d, std::span<const Problem> rows, const BatchConfig& cfg,
                         std::vector<Result>& results) {
  const auto wall0 = std::chrono::steady_clock::now();
  const long long total = static_cast<long long>(rows.size());
  const int order = rows.front().order;
  DeviceState& ds = device_state(cfg.device);
  std::lock_guard<std::mutex> lock(ds.mutex);
  check(cudaSetDevice(cfg.device), "cudaSetDevice");
  const Method method = rows.front().integrator.method;
  const bool group = cfg.kernel == BatchKernel::group;
  const BatchModule& mod = ds.batch_module(d, order, method, group);
  const void* kernel = reinterpret_cast<const void*>(mod.kernel);
  // Threads per trajectory, and the dynamic shared memory of a block: a group's workspace each
  // (erk::workspace_size scalars of batch_parts doubles, the CPU's layout).
  const int lanes = group ? cuda_kernels::group_lanes(order) : 1;
  const int w = d.state_dim() + d.control_dim();
  const long ws_scalars =
      with_tableau(method, [&](auto tab) { return erk::workspace_size<decltype(tab)>(d.state_dim()); });
  const std::size_t group_bytes =
      static_cast<std::size_t>(ws_scalars) * static_cast<std::size_t>(cuda_kernels::batch_parts(w, order)) * 8;
  int block = cfg.block;
  if (group && block % lanes != 0)
    throw Error(ErrorKind::invalid_input,
                fmt::format("backend 'cuda': option batch_block = {} is not a multiple of the {} threads of a "
                            "trajectory of the group kernel at order {}",
                            block, lanes, order));
  std::size_t smem = 0;
  std::string notes;
  if (group) {
    // As many groups per block as the option asks for and the device's shared memory per block takes.
    const auto per_block_max = static_cast<std::size_t>(ds.smem_per_block);
    if (group_bytes > per_block_max)
      throw Error(ErrorKind::unsupported,
                  fmt::format("backend 'cuda': the group kernel of model '{}' at order {} needs {} bytes of shared "
                              "memory per trajectory, more than the {} a block of device {} may have; option "
                              "batch_kernel=thread runs it",
                              d.name(), order, group_bytes, per_block_max, cfg.device));
    while (static_cast<std::size_t>(block / lanes) * group_bytes > per_block_max) block -= lanes;
    smem = static_cast<std::size_t>(block / lanes) * group_bytes;
    check(cudaFuncSetAttribute(kernel, cudaFuncAttributeMaxDynamicSharedMemorySize, static_cast<int>(smem)),
          "cudaFuncSetAttribute(sens_batch_group, max dynamic shared memory)");
    if (block != cfg.block) notes += fmt::format("; block {} (shared memory)", block);
  } else if (cudaFuncSetAttribute(kernel, cudaFuncAttributePreferredSharedMemoryCarveout, 0) != cudaSuccess) {
    // The thread kernel uses no shared memory: all of the unified L1 for its local memory.
    (void)cudaGetLastError();
    notes += "; L1 carve-out not set";
  }
  cudaFuncAttributes attr{};
  const bool have_attr = cudaFuncGetAttributes(&attr, kernel) == cudaSuccess;
  if (!have_attr) (void)cudaGetLastError();
  if (have_attr && block > attr.maxThreadsPerBlock)
    throw Error(ErrorKind::invalid_input,
                fmt::format("backend 'cuda': option batch_block = {} is more than the batch kernel of model '{}' can "
                            "launch ({} threads a block with its {} registers a thread)",
                            block, d.name(), attr.maxThreadsPerBlock, attr.numRegs));
  if (have_attr)
    notes += fmt::format("; kernel: {} registers, {} bytes of local memory a thread, {} bytes of shared memory a block",
                         attr.numRegs, attr.localSizeBytes, smem);
  int per_sm = cfg.blocks_per_sm;
  if (per_sm <= 0) {
    if (cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, kernel, block, smem) != cudaSuccess) {
      (void)cudaGetLastError();
      per_sm = 1;
      notes += "; occupancy unknown, 1 block per SM";
    }
    per_sm = std::max(1, per_sm);
  }
  const long long grid_max = static_cast<long long>(ds.sms) * per_sm;
  const long long per_grid = grid_max * (block / lanes);  // trajectories in flight

  const int rd = batch::row_doubles(d), od = batch::out_doubles(d, order);
  std::size_t free_b = 0, total_b = 0;
  check(cudaMemGetInfo(&free_b, &total_b), "cudaMemGetInfo");
  const std::size_t budget = std::min<std::size_t>(free_b / 8, std::size_t{256} << 20);
  const long long per_chunk = batch::chunk_rows(total, per_grid, batch::bytes_per_row(d, order), budget, cfg.chunk);
  const std::vector<batch::Chunk> plan = batch::chunks(total, per_chunk);
  const auto chunks = static_cast<long long>(plan.size());
  const int nslots = chunks > 1 ? 2 : 1;
  const auto cap = static_cast<std::size_t>(per_chunk);
  for (int k = 0; k < nslots; ++k) {
    BatchSlot& s = ds.batch_slot(k);
    s.count = 0;
    s.h_rows.ensure(cap * rd * sizeof(double), "batch rows (pinned)");
    s.h_options.ensure(cap * sizeof(IntegratorOptions), "batch integrator options (pinned)");
    s.h_out.ensure(cap * od * sizeof(double), "batch results (pinned)");
    s.h_stats.ensure(cap * sizeof(IntegrationStats), "batch statistics (pinned)");
    s.d_rows.ensure(cap * rd * sizeof(double), "batch rows");
    s.d_options.ensure(cap * sizeof(IntegratorOptions), "batch integrator options");
    s.d_out.ensure(cap * od * sizeof(double), "batch results");
    s.d_stats.ensure(cap * sizeof(IntegrationStats), "batch statistics");
    s.d_next.ensure(sizeof(unsigned long long), "batch work counter");
  }
  results.clear();
  results.resize(static_cast<std::size_t>(total));

  double gpu_ms = 0.0, kernel_ms = 0.0, host_ms = 0.0;
  // Waits for slot s's chunk and assembles its results (on the host's threads).
  auto collect = [&](BatchSlot& s) {
    if (s.count == 0) return;
    check(cudaEventSynchronize(s.done.get()), "sens_batch (chunk)");
    gpu_ms += elapsed_ms(s.start, s.done);
    kernel_ms += elapsed_ms(s.start, s.after_kernel);
    const auto h0 = std::chrono::steady_clock::now();
    const double* out = s.h_out.get();
    const auto* stats = reinterpret_cast<const IntegrationStats*>(s.h_stats.get());
    const long long first = s.first;
    parallel_rows(s.count, [&](long long k) {
      const auto i = static_cast<std::size_t>(first + k);
      results[i] = batch::assemble(d, rows[i], out + k * od, stats[k]);
    });
    host_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - h0).count();
    s.count = 0;
  };

  try {
    for (long long c = 0; c < chunks; ++c) {
      BatchSlot& s = ds.batch_slot(static_cast<int>(c % nslots));
      collect(s);  // the chunk that used this slot before (the other one keeps the device busy)
      const long long first = plan[static_cast<std::size_t>(c)].first, count = plan[static_cast<std::size_t>(c)].count;
      const auto h0 = std::chrono::steady_clock::now();
      batch::pack_rows(d, rows, static_cast<std::size_t>(first), static_cast<std::size_t>(count), s.h_rows.get(),
                       reinterpret_cast<IntegratorOptions*>(s.h_options.get()));
      host_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - h0).count();
      const cudaStream_t st = s.stream.get();
      const auto n = static_cast<std::size_t>(count);
      check(cudaEventRecord(s.start.get(), st), "cudaEventRecord");
      check(cudaMemcpyAsync(s.d_rows.get(), s.h_rows.get(), n * rd * sizeof(double), cudaMemcpyHostToDevice, st),
            "cudaMemcpyAsync (batch rows to device)");
      check(cudaMemcpyAsync(s.d_options.get(), s.h_options.get(), n * sizeof(IntegratorOptions), cudaMemcpyHostToDevice,
                            st),
            "cudaMemcpyAsync (batch options to device)");
      check(cudaMemsetAsync(s.d_next.get(), 0, sizeof(unsigned long long), st), "cudaMemsetAsync (work counter)");
      BatchArgs args{};
      args.count = count;
      args.row_doubles = rd;
      args.rows = s.d_rows.get();
      args.options = reinterpret_cast<const IntegratorOptions*>(s.d_options.get());
      args.out = s.d_out.get();
      args.stats = reinterpret_cast<IntegrationStats*>(s.d_stats.get());
      args.next = reinterpret_cast<unsigned long long*>(s.d_next.get());
      void* params[] = {&args};
      const long long per_block = block / lanes;  // trajectories a block runs at once
      const long long grid = std::min(grid_max, (count + per_block - 1) / per_block);
      check(cudaLaunchKernel(kernel, dim3(static_cast<unsigned>(grid)), dim3(static_cast<unsigned>(block)), params,
                             smem, st),
            "cudaLaunchKernel(sens_batch)");
      check(cudaEventRecord(s.after_kernel.get(), st), "cudaEventRecord");
      check(cudaMemcpyAsync(s.h_out.get(), s.d_out.get(), n * od * sizeof(double), cudaMemcpyDeviceToHost, st),
            "cudaMemcpyAsync (batch results to host)");
      check(cudaMemcpyAsync(s.h_stats.get(), s.d_stats.get(), n * sizeof(IntegrationStats), cudaMemcpyDeviceToHost, st),
            "cudaMemcpyAsync (batch statistics to host)");
      check(cudaEventRecord(s.done.get(), st), "cudaEventRecord");
      s.first = first;
      s.count = count;
    }
    for (long long c = std::max(0LL, chunks - nslots); c < chunks; ++c)
      collect(ds.batch_slot(static_cast<int>(c % nslots)));
  } catch (...) {
    for (int k = 0; k < nslots; ++k) {  // no copy may still write a pinned buffer that the next batch refills
      BatchSlot& s = ds.batch_slot(k);
      (void)cudaStreamSynchronize(s.stream.get());
      s.count = 0;
    }
    (void)cudaGetLastError();
    throw;
  }
  const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();
  results.front().diagnostics.push_back(fmt::format(
      "cuda batch: device {} ({}, sm_{}), order {}, {} rows in {} chunk(s) of at most {}, {} kernel ({} thread(s) a "
      "trajectory), persistent grid of {} blocks x {} threads ({} per SM), GPU time {:.3f} ms (kernels {:.3f} ms incl. "
      "the rows' upload), host packing and assembly {:.3f} ms, wall {:.3f} ms, module {} in {:.3f} s{}{}",
      cfg.device, ds.name, ds.arch, order, total, chunks, per_chunk, group ? "group" : "thread", lanes, grid_max, block,
      per_sm, gpu_ms, kernel_ms, host_ms, wall_ms, mod.from_cache ? "from the disk cache" : "compiled",
      mod.compile_seconds, notes,
      mod.cache_note.empty() ? std::string() : "; disk cache not written: " + mod.cache_note));
}

}  // namespace backends::cuda
SENS_END_NAMESPACE
