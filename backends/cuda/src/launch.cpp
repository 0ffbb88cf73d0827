#include "launch.hpp"

#include <algorithm>
#include <cstddef>

#include "cuda_error.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

namespace {

// Threads of a cooperative fold block (sens_chunks, sens_fold): one per map entry up to 256.
unsigned fold_threads(int ms) { return static_cast<unsigned>(((ms > 256 ? 256 : ms) + 31) / 32 * 32); }

void launch(cudaKernel_t kernel, unsigned grid, unsigned block, void** params, cudaStream_t stream, const char* what) {
  check(cudaLaunchKernel(reinterpret_cast<const void*>(kernel), dim3(grid), dim3(block), params, 0, stream), what);
}

}  // namespace

StepArgs make_args(const std::vector<double>& u, const std::vector<double>& p) {
  StepArgs a{};
  for (std::size_t i = 0; i < p.size() && i < static_cast<std::size_t>(cuda_kernels::max_params); ++i) a.p[i] = p[i];
  for (std::size_t i = 0; i < u.size() && i < static_cast<std::size_t>(SENS_MAX_WIDTH); ++i) a.u[i] = u[i];
  return a;
}

void launch_sub(const Module& mod, Slot& s, const LaunchEvents& ev, StepArgs args, const SubLaunch& l) {
  const cudaStream_t st = s.stream.get();
  check(cudaEventRecord(ev.start.get(), st), "cudaEventRecord");
  const std::size_t rec_bytes = static_cast<std::size_t>(l.count) * (l.n + 2) * sizeof(double);
  check(cudaMemcpyAsync(s.d_rec.get(), s.h_rec.get(), rec_bytes, cudaMemcpyHostToDevice, st),
        "cudaMemcpyAsync (records to device)");
  check(cudaEventRecord(s.copied.get(), st), "cudaEventRecord");
  args.count = l.count;
  args.records = s.d_rec.get();
  args.maps = s.d_maps.get();
  void* step_params[] = {&args};
  // One thread per step is latency-bound (docs/gpu.md): spread a sub-trajectory over all SMs with
  // blocks smaller than `block` when it has fewer than block * SMs steps.
  const long spread = (l.count + l.sms - 1) / l.sms;
  const int step_block = static_cast<int>(std::min<long>(l.block, std::max<long>(32, (spread + 31) / 32 * 32)));
  launch(mod.step, static_cast<unsigned>((l.count + step_block - 1) / step_block), static_cast<unsigned>(step_block),
         step_params, st, "cudaLaunchKernel(sens_step_maps)");
  check(cudaEventRecord(ev.after_step.get(), st), "cudaEventRecord");
  long long c = l.count;
  int chunk = l.chunk;
  double* in = s.d_maps.get();
  double* out = s.d_a.get();
  if (l.reduce == stepwise::Reduce::chunked) {  // one block per chunk of `chunk` steps, one thread per entry
    void* chunk_params[] = {&c, &chunk, &in, &out};
    const long long nchunks = (c + chunk - 1) / chunk;
    launch(mod.chunks, static_cast<unsigned>(nchunks), fold_threads(l.ms), chunk_params, st,
           "cudaLaunchKernel(sens_chunks)");
    c = nchunks;
    in = out;
  }
  check(cudaEventRecord(ev.after_chunks.get(), st), "cudaEventRecord");
  if (l.reduce != stepwise::Reduce::tree) {  // fold into acc after the previous sub-trajectory's fold
    double* acc = l.acc;
    check(cudaStreamWaitEvent(st, l.fold_done, 0), "cudaStreamWaitEvent");
    void* fold_params[] = {&c, &in, &acc};
    launch(mod.fold, 1, fold_threads(l.ms), fold_params, st, "cudaLaunchKernel(sens_fold)");
    check(cudaEventRecord(l.fold_done, st), "cudaEventRecord");
    check(cudaEventRecord(ev.stop.get(), st), "cudaEventRecord");
    check(cudaGetLastError(), "kernel launch");
    return;
  }
  while (c > 1) {
    const long long g = (c + l.block - 1) / l.block;
    void* red_params[] = {&c, &in, &out};
    launch(mod.reduce, static_cast<unsigned>(g), static_cast<unsigned>(l.block), red_params, st,
           "cudaLaunchKernel(sens_reduce)");
    c = g;
    in = out;
    out = (out == s.d_a.get()) ? s.d_b.get() : s.d_a.get();
  }
  check(cudaMemcpyAsync(s.h_out.get(), in, static_cast<std::size_t>(l.ms) * sizeof(double), cudaMemcpyDeviceToHost, st),
        "cudaMemcpyAsync (map to host)");
  check(cudaEventRecord(ev.stop.get(), st), "cudaEventRecord");
  check(cudaGetLastError(), "kernel launch");
}

void launch_step_maps(const Module& mod, StepArgs args, cudaStream_t stream) {
  void* params[] = {&args};
  launch(mod.step, static_cast<unsigned>((args.count + 127) / 128), 128, params, stream,
         "cudaLaunchKernel(sens_step_maps)");
}

}  // namespace backends::cuda
SENS_END_NAMESPACE
