#include "pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <sens/sensitivity/compose.hpp>
#include <utility>

SENS_BEGIN_NAMESPACE
namespace backends::parallel {

Pipeline::Pipeline(ThreadPool& pool, std::unique_ptr<StepWork> work, const PipelineConfig& config)
    : m_pool(pool),
      m_work(std::move(work)),
      m_cfg(config),
      m_tree(config.options.reduce == stepwise::Reduce::tree),
      m_chunk(config.options.reduce == stepwise::Reduce::chunked ? config.options.chunk : 0),
      m_max_in_flight(in_flight_per_worker * config.workers),
      m_acc(static_cast<std::size_t>(sens::map_size(config.w, config.order)), 0.0),
      m_fold_tmp(m_acc.size()),
      m_groups(config.w, config.order) {}

double* Pipeline::records(long capacity) {
  if (m_current.capacity() == 0) {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (!m_free.empty()) {
      m_current = std::move(m_free.back());
      m_free.pop_back();
    }
  }
  const std::size_t need = static_cast<std::size_t>(capacity) * (m_cfg.n + 2);
  if (m_current.size() < need) m_current.resize(need);
  return m_current.data();
}

void Pipeline::submit(long count) {
  {
    std::unique_lock<std::mutex> lock(m_mutex);
    m_room.wait(lock, [this] { return m_cancel || m_submitted - m_retired < m_max_in_flight; });
    if (m_cancel) return;  // failed: the driver stops at its next failed()
    m_tasks.push_back({m_submitted++, std::move(m_current), count});
    ++m_outstanding;
    m_peak = std::max(m_peak, m_submitted - m_retired);
  }
  m_current = {};
  m_pool.post([self = shared_from_this()] { self->run_one(); });
}

bool Pipeline::failed() const noexcept { return m_cancel.load(std::memory_order_relaxed); }

std::vector<double> Pipeline::finish() {
  std::unique_lock<std::mutex> lock(m_mutex);
  // After a failure the fold never reaches the end: m_cancel ends the wait.
  m_done.wait(lock, [this] { return m_outstanding == 0 && (m_cancel || m_tree || m_next_fold == m_submitted); });
  if (m_error) std::rethrow_exception(m_error);
  assert(!m_cancel);  // only a failure or abandon() cancels
  if (!m_tree) return m_acc;
  // The last (incomplete) group after the complete ones, which are all in m_groups by now.
  stepwise::TreeReducer tail(m_cfg.w, m_cfg.order);
  for (auto& [index, map] : m_sub_maps) tail.push(map.data());
  if (tail.count() > 0) m_groups.push(tail.finish().data());
  return m_groups.finish();
}

std::exception_ptr Pipeline::abandon() noexcept {
  std::unique_lock<std::mutex> lock(m_mutex);
  cancel_locked();
  m_done.wait(lock, [this] { return m_outstanding == 0; });
  return m_error;
}

std::string Pipeline::describe(const stepwise::DriverTimes& times) const {
  std::lock_guard<std::mutex> lock(m_mutex);
  const stepwise::DriverOptions& o = m_cfg.options;
  const std::string chunk = m_chunk > 0 ? fmt::format(", chunk {}", m_chunk) : std::string();
  const std::string width = m_cfg.w > SENS_MAX_WIDTH
                                ? fmt::format(", run-time width {} (blocks of {} directions)", m_cfg.w, SENS_MAX_WIDTH)
                                : std::string();
  return fmt::format(
      "parallel: {} threads ({} workers), nsub {}, tail_nsub {}, reduce {}{}{}; {} sub-trajectories, in flight: "
      "peak {}, limit {}; hand-offs {:.3f} ms (waits for the workers included), tail after the state integration "
      "{:.3f} ms",
      m_cfg.threads, m_cfg.workers, o.nsub, o.tail_nsub, stepwise::reduce_name(o.reduce), chunk, width,
      times.sub_trajectories, m_peak, m_max_in_flight, times.handoff_ms, times.tail_ms);
}

void Pipeline::cancel_locked() {
  m_cancel = true;
  m_room.notify_all();
  m_done.notify_all();
}

void Pipeline::retire_one() {
  ++m_retired;
  m_room.notify_one();
}

void Pipeline::recycle(std::vector<double>&& buffer) {
  if (static_cast<long>(m_free.size()) < m_max_in_flight + 1) m_free.push_back(std::move(buffer));
}

// One posted job: the oldest task not yet taken.
void Pipeline::run_one() {
  std::unique_lock<std::mutex> lock(m_mutex);
  Task task = std::move(m_tasks.front());
  m_tasks.pop_front();
  if (!m_cancel) {
    try {
      lock.unlock();
      std::vector<double> map;
      const bool done = m_tree ? m_work->tree_map(task.records.data(), task.count, map, m_cancel)
                               : m_work->chunk_maps(task.records.data(), task.count, m_chunk, map, m_cancel);
      lock.lock();
      recycle(std::move(task.records));
      if (done && !m_cancel) {
        if (m_tree) {
          add_tree_map(lock, task.index, std::move(map));
        } else {
          m_pending.emplace(task.index, std::move(map));
          fold_ready(lock);
        }
      }
    } catch (...) {
      if (!lock.owns_lock()) lock.lock();
      if (!m_error) m_error = std::current_exception();
      cancel_locked();  // the result is lost: skip the rest
    }
  } else {
    recycle(std::move(task.records));
  }
  if (--m_outstanding == 0) m_done.notify_all();
}

// Folds every sub-trajectory that is next in time order into m_acc. Called with the lock held; one
// worker folds at a time, the others go on computing maps meanwhile.
void Pipeline::fold_ready(std::unique_lock<std::mutex>& lock) {
  if (m_folding) return;
  m_folding = true;
  for (auto it = m_pending.find(m_next_fold); it != m_pending.end() && !m_cancel; it = m_pending.find(m_next_fold)) {
    std::vector<double> maps = std::move(it->second);
    m_pending.erase(it);
    lock.unlock();
    m_work->fold(m_acc, m_fold_tmp, maps.data(), static_cast<long>(maps.size()) / static_cast<long>(m_acc.size()));
    lock.lock();
    ++m_next_fold;
    retire_one();
  }
  m_folding = false;
  m_done.notify_all();
}

// A sub-trajectory's tree map: the worker that completes a group of group_size consecutive ones
// reduces it; complete groups go into m_groups in time order.
void Pipeline::add_tree_map(std::unique_lock<std::mutex>& lock, long index, std::vector<double> map) {
  m_sub_maps.emplace(index, std::move(map));
  retire_one();
  const long g = index / group_size;
  if (++m_group_count[g] < group_size) return;
  m_group_count.erase(g);
  std::vector<std::vector<double>> maps;
  maps.reserve(group_size);
  for (long k = g * group_size; k < (g + 1) * group_size; ++k) {
    auto it = m_sub_maps.find(k);
    maps.push_back(std::move(it->second));
    m_sub_maps.erase(it);
  }
  lock.unlock();
  stepwise::TreeReducer red(m_cfg.w, m_cfg.order);
  for (const auto& mp : maps) red.push(mp.data());
  std::vector<double> group = red.finish();
  lock.lock();
  m_group_maps.emplace(g, std::move(group));
  for (auto it = m_group_maps.find(m_next_group); it != m_group_maps.end(); it = m_group_maps.find(m_next_group)) {
    m_groups.push(it->second.data());
    m_group_maps.erase(it);
    ++m_next_group;
  }
}

}  // namespace backends::parallel
SENS_END_NAMESPACE
