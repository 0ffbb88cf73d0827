#include "thread_pool.hpp"

#include <fmt/format.h>

#include <sens/error.hpp>
#include <system_error>
#include <utility>

SENS_BEGIN_NAMESPACE
namespace backends::parallel {

ThreadPool::ThreadPool(int workers) {
  m_threads.reserve(static_cast<std::size_t>(workers));
  try {
    for (int k = 0; k < workers; ++k) m_threads.emplace_back([this] { loop(); });
  } catch (const std::system_error& e) {
    const std::size_t started = m_threads.size();
    stop();
    throw Error(ErrorKind::unsupported,
                fmt::format("backend 'parallel': could not start worker thread {} of {} ({}); option threads "
                            "asks for fewer",
                            started + 1, workers, e.what()));
  }
}

ThreadPool::~ThreadPool() { stop(); }

void ThreadPool::post(std::function<void()> job) {
  {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_jobs.push_back(std::move(job));
  }
  m_wake.notify_one();
}

void ThreadPool::loop() {
  std::unique_lock<std::mutex> lock(m_mutex);
  for (;;) {
    m_wake.wait(lock, [this] { return m_stop || !m_jobs.empty(); });
    if (m_jobs.empty()) return;  // stopping, nothing left
    std::function<void()> job = std::move(m_jobs.front());
    m_jobs.pop_front();
    lock.unlock();
    job();
    job = nullptr;  // release what the job holds before waiting again
    lock.lock();
  }
}

void ThreadPool::stop() {
  {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_stop = true;
  }
  m_wake.notify_all();
  for (auto& t : m_threads) t.join();
  m_threads.clear();
}

ThreadPool& Pools::get(int workers) {
  std::lock_guard<std::mutex> lock(m_mutex);
  std::unique_ptr<ThreadPool>& p = m_by_workers[workers];
  if (!p) p = std::make_unique<ThreadPool>(workers);
  return *p;
}

}  // namespace backends::parallel
SENS_END_NAMESPACE
