#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <sens/backend_support.hpp>
#include <sens/backends/parallel.hpp>
#include <sens/backends/stepwise_host.hpp>
#include <sens/error.hpp>
#include <sens/integrator/rk87.hpp>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace backends::parallel {

namespace {

using stepwise::StepRecords;

// Sub-trajectory maps are reduced in groups of this many consecutive ones by the worker that
// completes the group, so that the calling thread's final reduction stays short.
constexpr long group_size = 64;

// Worker threads that run posted jobs in order, kept alive between propagations.
class ThreadPool {
 public:
  explicit ThreadPool(int workers) {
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
  ~ThreadPool() { stop(); }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // job must not throw.
  void post(std::function<void()> job) {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      m_jobs.push_back(std::move(job));
    }
    m_wake.notify_one();
  }

 private:
  void loop() {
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
  void stop() {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      m_stop = true;
    }
    m_wake.notify_all();
    for (auto& t : m_threads) t.join();
    m_threads.clear();
  }

  std::mutex m_mutex;
  std::condition_variable m_wake;
  std::deque<std::function<void()>> m_jobs;
  bool m_stop = false;
  std::vector<std::thread> m_threads;
};

// One pool per worker count, created on first use (the threads sweep of bench/device keeps five).
struct Pools {
  std::mutex mutex;
  std::map<int, std::unique_ptr<ThreadPool>> by_workers;

  ThreadPool& get(int workers) {
    std::lock_guard<std::mutex> lock(mutex);
    std::unique_ptr<ThreadPool>& p = by_workers[workers];
    if (!p) p = std::make_unique<ThreadPool>(workers);
    return *p;
  }
};

// The work of one propagation on the pool. Tasks are sub-trajectories, one job each; results are
// the running product (chunked, sequential) or group maps (tree). Jobs hold the pipeline by
// shared_ptr, and the caller waits for all of them (finish, or abandon when the integration
// throws) before the model and controls it points to go away.
template <int W>
class Pipeline : public std::enable_shared_from_this<Pipeline<W>> {
 public:
  // chunk = 0: every per-step map goes to the serial fold (reduce=sequential); chunk >= 1: the
  // worker folds each chunk of `chunk` steps of its sub-trajectory first (reduce=chunked).
  Pipeline(ThreadPool& pool, const Dynamics& d, const double* u, const double* params, int order, bool sequential,
           int chunk)
      : m_pool(pool),
        m_d(d),
        m_u(u),
        m_params(params),
        m_order(order),
        m_n(d.state_dim()),
        m_w(d.state_dim() + d.control_dim()),
        m_ms(sens::map_size(m_w, order)),
        m_sequential(sequential),
        m_chunk(chunk),
        m_acc(static_cast<std::size_t>(m_ms), 0.0),
        m_fold_tmp(static_cast<std::size_t>(m_ms)) {
    assert(m_w == W);  // compose_map_fixed<W>: the pipeline is made by with_width(w)
  }
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  void submit(StepRecords&& rec) {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      m_tasks.push_back({m_submitted++, std::move(rec)});
      ++m_outstanding;
    }
    m_pool.post([self = this->shared_from_this()] { self->run_one(); });
  }

  // Waits for every task, reduces what is left and returns the map of the whole trajectory.
  std::vector<double> finish() {
    std::unique_lock<std::mutex> lock(m_mutex);
    // After a failed task the fold never reaches the end: m_cancel ends the wait.
    m_done.wait(lock,
                [this] { return m_outstanding == 0 && (m_cancel || !m_sequential || m_next_fold == m_submitted); });
    if (m_error) std::rethrow_exception(m_error);
    if (m_sequential) return m_acc;
    // The last (incomplete) group, then all groups in time order.
    stepwise::TreeReducer tail(m_w, m_order);
    for (auto& [index, map] : m_sub_maps) tail.push(map.data());
    const long last_group = m_submitted / group_size;
    if (tail.count() > 0) m_group_maps[last_group] = tail.finish();
    stepwise::TreeReducer all(m_w, m_order);
    for (auto& [g, map] : m_group_maps) all.push(map.data());
    return all.finish();
  }

  // The caller gives up (its integration threw): tasks not yet started are skipped; returns once
  // no job of this pipeline is computing or folding.
  void abandon() {
    std::unique_lock<std::mutex> lock(m_mutex);
    m_cancel = true;
    m_done.wait(lock, [this] { return m_outstanding == 0; });
  }

 private:
  struct Task {
    long index;
    StepRecords rec;
  };

  // All per-step maps of a sub-trajectory, back to back (sequential mode), or its chunk maps
  // (chunked mode: chunk c = the fold of steps [c chunk, (c + 1) chunk) in time order, the
  // arithmetic of sens::fold_range and of the GPU's sens_chunks). In chunked mode each step's
  // map goes straight into its chunk's running product, so the sub-trajectory's per-step maps are
  // never stored (nsub x 2 kB at order 2 that were written, zeroed and read back).
  std::vector<double> step_maps(const StepRecords& rec) const {
    const long count = rec.size();
    if (m_chunk <= 1) {
      std::vector<double> maps(static_cast<std::size_t>(count) * m_ms);
      for (long j = 0; j < count; ++j) step_map(rec, j, maps.data() + j * m_ms);
      return maps;
    }
    const long nchunks = (count + m_chunk - 1) / m_chunk;
    std::vector<double> chunks(static_cast<std::size_t>(nchunks) * m_ms), work(3 * static_cast<std::size_t>(m_ms));
    double* map = work.data();
    for (long c = 0; c < nchunks; ++c) {
      const long first = c * m_chunk, last = std::min<long>(first + m_chunk, count);
      double* acc = work.data() + m_ms;
      double* next = work.data() + 2 * m_ms;
      step_map(rec, first, acc);
      for (long j = first + 1; j < last; ++j) {  // acc = map_j o acc
        step_map(rec, j, map);
        sens::compose_map_fixed<W>(m_order, map, acc, next);
        std::swap(acc, next);
      }
      std::copy(acc, acc + m_ms, chunks.data() + c * m_ms);
    }
    return chunks;
  }

  void step_map(const StepRecords& rec, long j, double* out) const {
    stepwise::step_map_cpu<W>(m_d, m_order, rec.t[static_cast<std::size_t>(j)], rec.h[static_cast<std::size_t>(j)],
                              rec.x.data() + j * m_n, m_u, m_params, out);
  }

  // Sequential mode: folds every sub-trajectory that is next in time order into m_acc. Called with
  // the lock held; one worker folds at a time, the others go on computing maps meanwhile.
  void fold_ready(std::unique_lock<std::mutex>& lock) {
    if (m_folding) return;
    m_folding = true;
    for (auto it = m_pending.find(m_next_fold); it != m_pending.end(); it = m_pending.find(m_next_fold)) {
      std::vector<double> maps = std::move(it->second);
      m_pending.erase(it);
      lock.unlock();
      const long count = static_cast<long>(maps.size()) / m_ms;
      for (long j = 0; j < count; ++j) {  // acc = map_j o acc, strictly in time order
        sens::compose_map_fixed<W>(m_order, maps.data() + j * m_ms, m_acc.data(), m_fold_tmp.data());
        m_acc.swap(m_fold_tmp);
      }
      lock.lock();
      ++m_next_fold;
    }
    m_folding = false;
    m_done.notify_all();
  }

  std::vector<double> sub_map(const StepRecords& rec) const {
    stepwise::TreeReducer red(m_w, m_order);
    std::vector<double> map(static_cast<std::size_t>(m_ms));
    for (long j = 0; j < rec.size(); ++j) {
      stepwise::step_map_cpu<W>(m_d, m_order, rec.t[j], rec.h[j], rec.x.data() + j * m_n, m_u, m_params, map.data());
      red.push(map.data());
    }
    return red.finish();
  }

  // One posted job: the oldest task not yet taken.
  void run_one() {
    std::unique_lock<std::mutex> lock(m_mutex);
    Task task = std::move(m_tasks.front());
    m_tasks.pop_front();
    if (!m_cancel) {
      try {
        lock.unlock();
        std::vector<double> map = m_sequential ? step_maps(task.rec) : sub_map(task.rec);
        lock.lock();
        if (m_sequential) {
          m_pending.emplace(task.index, std::move(map));
          fold_ready(lock);
        } else {
          m_sub_maps.emplace(task.index, std::move(map));
          const long g = task.index / group_size;
          if (++m_group_count[g] == group_size) {  // this worker reduces the complete group
            m_group_count.erase(g);
            std::vector<std::vector<double>> maps;
            maps.reserve(group_size);
            for (long k = g * group_size; k < (g + 1) * group_size; ++k) {
              auto it = m_sub_maps.find(k);
              maps.push_back(std::move(it->second));
              m_sub_maps.erase(it);
            }
            lock.unlock();
            stepwise::TreeReducer red(m_w, m_order);
            for (const auto& mp : maps) red.push(mp.data());
            std::vector<double> gm = red.finish();
            lock.lock();
            m_group_maps.emplace(g, std::move(gm));
          }
        }
      } catch (...) {
        if (!lock.owns_lock()) lock.lock();
        if (!m_error) m_error = std::current_exception();
        m_cancel = true;  // the result is lost: skip the rest
      }
    }
    if (--m_outstanding == 0) m_done.notify_all();
  }

  ThreadPool& m_pool;
  const Dynamics& m_d;
  const double* m_u;
  const double* m_params;
  int m_order, m_n, m_w, m_ms;
  bool m_sequential;
  int m_chunk;
  std::vector<double> m_acc, m_fold_tmp;          // sequential mode: running product (D form)
  std::map<long, std::vector<double>> m_pending;  // sequential mode: step maps waiting for their turn
  long m_next_fold = 0;
  bool m_folding = false;
  std::mutex m_mutex;
  std::condition_variable m_done;
  std::deque<Task> m_tasks;
  std::map<long, std::vector<double>> m_sub_maps;    // finished sub-trajectories not yet grouped
  std::map<long, long> m_group_count;                // finished sub-trajectories per group
  std::map<long, std::vector<double>> m_group_maps;  // reduced groups
  long m_submitted = 0, m_outstanding = 0;
  bool m_cancel = false;
  std::exception_ptr m_error;
};

std::vector<OptionSpec> parallel_options() {
  return {
      {"nsub", "128", "steps per sub-trajectory handed to a worker (>= 1)"},
      {"reduce", "chunked",
       "chunked: each worker folds every chunk of `chunk` steps of its sub-trajectory in time order, then the chunk "
       "maps are folded in time order by one worker at a time (as accurate as sequential, docs/gpu.md); sequential: "
       "every per-step map folded in time order by one worker at a time (the fold is serial); tree: balanced trees "
       "within and across sub-trajectories (parallel, ~1e-8 after 100 revolutions)"},
      {"chunk", "16", "steps per chunk of reduce=chunked (>= 1); chunks start at each sub-trajectory's first step"},
      {"tail_nsub", "16",
       "steps per sub-trajectory once the rest of the trajectory (estimated from the mean step so far) would fit in "
       "one sub-trajectory per worker (0: off), so that the work left when the state integration ends is one short "
       "hand-off"},
      {"threads", "0", "threads in all, the integrating one included (0: the hardware threads; >= 2 uses workers)"}};
}

class Backend final : public SensitivityBackend {
 public:
  Backend() : SensitivityBackend({parallel::name, parallel::description, {1, 2}, true, parallel_options()}) {}
  Result run(const Dynamics& d, const Problem& p) const override;

 private:
  mutable Pools m_pools;  // the worker threads, by worker count
};

Result Backend::run(const Dynamics& d, const Problem& p) const {
  const OptionValues opts(*this, p.options);
  const long nsub = opts.integer("nsub", 1, 100'000'000);
  const long tail_nsub = opts.integer("tail_nsub", 0, 100'000'000);
  long threads = opts.integer("threads", 0, 4096);
  if (threads == 0) threads = std::max(2u, std::thread::hardware_concurrency());
  const int workers = static_cast<int>(std::max(1L, threads - 1));
  const std::string reduce = opts.choice("reduce", {"chunked", "sequential", "tree"});
  const bool sequential = reduce != "tree";
  const int chunk = reduce == "chunked" ? static_cast<int>(opts.integer("chunk", 1, 1L << 20)) : 0;
  if (p.order != 1 && p.order != 2)
    throw Error(ErrorKind::unsupported,
                fmt::format("backend 'parallel' computes orders 1 and 2, but order {} was requested", p.order));

  Result r = make_result(d, p);
  const int n = r.n, m = r.m, w = n + m;
  r.xf = p.x0;
  std::vector<double> map;
  IntegrationStats stats;
  stepwise::with_width(w, [&](auto width) {
    constexpr int W = decltype(width)::value;
    auto pipe =
        std::make_shared<Pipeline<W>>(m_pools.get(workers), d, p.u.data(), p.params.data(), p.order, sequential, chunk);
    // Should the integration throw, the jobs must be done with d and p before they go away.
    struct Abandon {
      Pipeline<W>* pipe;
      ~Abandon() {
        if (pipe) pipe->abandon();
      }
    } guard{pipe.get()};
    StepRecords rec;
    rec.n = n;
    auto fresh = [&] {
      rec = StepRecords{};
      rec.n = n;
      rec.t.reserve(static_cast<std::size_t>(std::min(nsub, 1L << 20)));
      rec.h.reserve(rec.t.capacity());
      rec.x.reserve(rec.t.capacity() * static_cast<std::size_t>(n));
    };
    fresh();
    long recorded = 0;
    auto obs = [&](double tj, double hj, const double* xj, const double*) {
      rec.push(tj, hj, xj);
      if (p.record_mesh) {
        r.mesh_t.push_back(tj);
        r.mesh_h.push_back(hj);
      }
      // Near the end hand off every tail_nsub steps (the cuda backend's tail_nsub): with the
      // default nsub and tail_nsub, multiples of 16, the chunks stay those of the cuda backend.
      ++recorded;
      const bool tail =
          tail_nsub > 0 && tail_nsub < nsub &&
          stepwise::fewer_steps_left_than(p.t0, p.tf, tj + hj, recorded, static_cast<double>(nsub) * workers);
      const long limit = tail ? tail_nsub : nsub;
      if (rec.size() >= limit && rec.size() % limit == 0) {
        pipe->submit(std::move(rec));
        fresh();
      }
    };
    BoundRhs<double> f{d, p.u.data(), p.params.data()};
    Rk87Workspace<double> ws(n);
    stats = rk87_integrate(f, n, n, p.t0, p.tf, r.xf.data(), p.integrator, ws, obs);
    if (rec.size() > 0) pipe->submit(std::move(rec));
    guard.pipe = nullptr;  // finish() waits for every job
    map = pipe->finish();
  });
  require_success(parallel::name, stats, p);
  r.steps = stats.steps;
  r.rejected_steps = stats.rejected_steps;
  r.rhs_evaluations = stats.rhs_evaluations + 13 * stats.steps;  // the per-step re-takes, in the derivative scalar
  stepwise::extract_result(n, m, p.order, map.data(), r);
  r.diagnostics.push_back(fmt::format("parallel: {} threads ({} workers), nsub {}, tail_nsub {}, reduce {}{}",
                                      workers + 1, workers, nsub, tail_nsub, reduce,
                                      chunk > 0 ? fmt::format(", chunk {}", chunk) : std::string()));
  return r;
}

}  // namespace

std::unique_ptr<SensitivityBackend> create() { return std::make_unique<Backend>(); }

}  // namespace backends::parallel
SENS_END_NAMESPACE
