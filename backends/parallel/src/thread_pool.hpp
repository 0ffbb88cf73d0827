// sens backend `parallel`: the worker threads, kept alive between propagations (starting and
// joining 15 threads cost 2-3 ms on the 2-core dev VM, the state integration of several days of
// the seed orbit).
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <sens/config.hpp>
#include <thread>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::parallel {

// Worker threads that run posted jobs in the order they were posted.
class ThreadPool {
 public:
  // Throws Error(unsupported) naming the thread that could not be started.
  explicit ThreadPool(int workers);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // job must not throw.
  void post(std::function<void()> job);

 private:
  void loop();
  void stop();

  std::mutex m_mutex;
  std::condition_variable m_wake;
  std::deque<std::function<void()>> m_jobs;
  bool m_stop = false;
  std::vector<std::thread> m_threads;
};

// One pool per worker count, created on first use (the threads sweep of bench/device keeps five).
class Pools {
 public:
  ThreadPool& get(int workers);

 private:
  std::mutex m_mutex;
  std::map<int, std::unique_ptr<ThreadPool>> m_by_workers;
};

}  // namespace backends::parallel
SENS_END_NAMESPACE
