#include "executor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <sens/backends/stepwise_host.hpp>
#include <sens/sensitivity/compose.hpp>

#include "cuda_error.hpp"

SENS_BEGIN_NAMESPACE
namespace backends::cuda {

namespace {

double elapsed_ms(const Event& a, const Event& b) {
  float v = 0.0f;
  return cudaEventElapsedTime(&v, a.get(), b.get()) == cudaSuccess ? static_cast<double>(v) : 0.0;
}

}  // namespace

CudaExecutor::CudaExecutor(DeviceState& ds, const Module& mod, const Dynamics& d, const Problem& p,
                           const CudaConfig& cfg)
    : m_ds(ds),
      m_mod(mod),
      m_cfg(cfg),
      m_w(d.state_dim() + d.control_dim()),
      m_order(p.order),
      m_args(make_args(p.u, p.params)),
      m_folds(cfg.options.reduce != stepwise::Reduce::tree) {
  const int n = d.state_dim();
  const int ms = sens::map_size(m_w, p.order);
  m_launch.n = n;
  m_launch.ms = ms;
  m_launch.block = cfg.block;
  m_launch.sms = ds.sms;
  m_launch.reduce = cfg.options.reduce;
  m_launch.chunk = cfg.options.chunk;
  const std::size_t cap = static_cast<std::size_t>(cfg.options.nsub);
  const std::size_t level_maps = std::max((cap + cfg.block - 1) / cfg.block,
                                          (cap + cfg.options.chunk - 1) / static_cast<std::size_t>(cfg.options.chunk));
  for (int k = 0; k < cfg.streams; ++k) {
    Slot& s = ds.slot(k);
    s.sub = -1;
    s.h_rec.ensure(cap * (n + 2) * sizeof(double), "step records (pinned)");
    s.h_out.ensure(static_cast<std::size_t>(ms) * sizeof(double), "sub-trajectory map (pinned)");
    s.d_rec.ensure(cap * (n + 2) * sizeof(double), "step records");
    s.d_maps.ensure(cap * ms * sizeof(double), "per-step maps");
    s.d_a.ensure(level_maps * ms * sizeof(double), "reduction level");
    s.d_b.ensure(level_maps * ms * sizeof(double), "reduction level");
  }
  if (m_folds) {
    m_launch.acc = ds.acc.ensure(static_cast<std::size_t>(ms) * sizeof(double), "running product");
    m_launch.fold_done = ds.fold_done.get();
    const cudaStream_t s0 = ds.slot(0).stream.get();
    check(cudaMemsetAsync(m_launch.acc, 0, static_cast<std::size_t>(ms) * sizeof(double), s0),
          "cudaMemsetAsync");  // D = 0: identity
    check(cudaEventRecord(m_launch.fold_done, s0), "cudaEventRecord");
  }
}

double* CudaExecutor::records(long capacity) {
  assert(capacity <= m_cfg.options.nsub);  // hand-offs at multiples of 16 never exceed nsub
  (void)capacity;
  return m_ds.slot(m_cur).h_rec.get();
}

void CudaExecutor::submit(long count) {
  Slot& s = m_ds.slot(m_cur);
  m_launch.count = count;
  launch_sub(m_mod, s, m_ds.launch_events(static_cast<std::size_t>(m_subs)), m_args, m_launch);
  s.sub = m_subs++;
  m_cur = (m_cur + 1) % m_cfg.streams;
  harvest(m_ds.slot(m_cur));  // its previous sub-trajectory, long done in the normal case
}

// Frees a slot for the next sub-trajectory: with a fold, only its records need to be on the
// device (later launches on its stream queue behind its kernels); the tree's map is read back.
void CudaExecutor::harvest(Slot& s) {
  if (s.sub < 0) return;
  check(cudaEventSynchronize(s.copied.get()), "cudaEventSynchronize (records to device)");
  if (!m_folds) {
    check(cudaEventSynchronize(m_ds.launch_events(static_cast<std::size_t>(s.sub)).stop.get()),
          "cudaEventSynchronize (sub-trajectory kernels)");
    if (static_cast<long>(m_sub_maps.size()) <= s.sub) m_sub_maps.resize(static_cast<std::size_t>(s.sub) + 1);
    m_sub_maps[static_cast<std::size_t>(s.sub)].assign(s.h_out.get(), s.h_out.get() + m_launch.ms);
  }
  s.sub = -1;
}

std::vector<double> CudaExecutor::finish() {
  for (int k = 0; k < m_cfg.streams; ++k) harvest(m_ds.slot(k));
  for (long k = 0; k < m_subs; ++k) {
    const LaunchEvents& ev = m_ds.launch_events(static_cast<std::size_t>(k));
    check(cudaEventSynchronize(ev.stop.get()), "cudaEventSynchronize (sub-trajectory kernels)");
    m_gpu_ms += elapsed_ms(ev.start, ev.stop);
    m_step_ms += elapsed_ms(ev.start, ev.after_step);
    m_chunk_ms += elapsed_ms(ev.after_step, ev.after_chunks);
    m_fold_ms += elapsed_ms(ev.after_chunks, ev.stop);
  }
  std::vector<double> map(static_cast<std::size_t>(m_launch.ms), 0.0);  // D = 0: identity (no step)
  if (m_folds) {
    if (m_subs > 0) {
      check(cudaEventSynchronize(m_launch.fold_done), "cudaEventSynchronize (fold)");
      check(cudaMemcpy(map.data(), m_launch.acc, map.size() * sizeof(double), cudaMemcpyDeviceToHost),
            "cudaMemcpy (product to host)");
    }
    return map;
  }
  stepwise::TreeReducer red(m_w, m_order);
  for (const auto& sm : m_sub_maps) red.push(sm.data());
  return red.finish();
}

std::exception_ptr CudaExecutor::abandon() noexcept {
  try {
    for (int k = 0; k < m_cfg.streams; ++k) {  // the slots exist: the constructor made them
      Slot& s = m_ds.slot(k);
      (void)cudaStreamSynchronize(s.stream.get());
      s.sub = -1;
    }
  } catch (...) {  // nothing to add to the error being reported
  }
  (void)cudaGetLastError();
  return nullptr;
}

std::string CudaExecutor::describe(const stepwise::DriverTimes& times) const {
  const stepwise::DriverOptions& o = m_cfg.options;
  return fmt::format(
      "cuda: device {} ({}, sm_{}), reduce {}, chunk {}, nsub {}, tail_nsub {}, block {}, streams {}, {} "
      "sub-trajectories, GPU time {:.3f} ms (step maps {:.3f}, chunks {:.3f}, fold incl. wait {:.3f}), host "
      "launch+harvest in the integration {:.3f} ms, tail after the state integration {:.3f} ms, module {} in {:.3f} "
      "s, device set up once per process in {:.3f} s (both before the propagation, outside its seconds){}",
      m_cfg.device, m_ds.name, m_ds.arch, stepwise::reduce_name(o.reduce), o.chunk, o.nsub, o.tail_nsub, m_cfg.block,
      m_cfg.streams, m_subs, m_gpu_ms, m_step_ms, m_chunk_ms, m_fold_ms, times.handoff_ms, times.tail_ms,
      m_mod.from_cache ? "from the disk cache" : "compiled", m_mod.compile_seconds, m_ds.setup_seconds,
      m_mod.cache_note.empty() ? std::string() : "; disk cache not written: " + m_mod.cache_note);
}

}  // namespace backends::cuda
SENS_END_NAMESPACE
