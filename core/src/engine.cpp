#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <new>
#include <sens/backend_support.hpp>
#include <sens/batch.hpp>
#include <sens/engine.hpp>
#include <sens/error.hpp>
#include <span>
#include <thread>

SENS_BEGIN_NAMESPACE

namespace {

void check_finite(const std::vector<double>& v, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw Error(ErrorKind::invalid_input,
                  fmt::format("{} component {} must be finite, but a value of {} was given", what, i, v[i]));
    }
  }
}

// The entry of a flat row-major array of the given extents, as "[i][j][k]".
std::string entry_name(std::size_t flat, std::span<const std::size_t> extents) {
  std::vector<std::size_t> idx(extents.size());
  for (std::size_t d = extents.size(); d-- > 0;) {
    idx[d] = flat % extents[d];
    flat /= extents[d];
  }
  std::string s;
  for (std::size_t i : idx) s += fmt::format("[{}]", i);
  return s;
}

// What a backend returned: the sizes its dimension and order imply (a broken backend is an
// Error(plugin)), finite values throughout (else the result becomes a non_finite failure naming the
// entry, its arrays cleared). A partial result (status not success) is checked for what it holds.
void check_result(const SensitivityBackend& b, const Dynamics& d, const Problem& p, Result& r) {
  const auto n = static_cast<std::size_t>(d.state_dim());
  const auto m = static_cast<std::size_t>(d.control_dim());
  struct Part {
    const char* name;
    const std::vector<double>& values;
    std::vector<std::size_t> extents;
  };
  const std::size_t q = p.wrt.size(), w = n + m + q;
  std::vector<Part> parts = {{"xf", r.xf, {n}}};
  if (p.order >= 1) {
    parts.push_back({"stm", r.stm, {n, n}});
    if (m > 0) parts.push_back({"dxf_du", r.dxf_du, {n, m}});
    if (q > 0) parts.push_back({"dxf_dp", r.dxf_dp, {n, q}});
  }
  if (p.order >= 2) parts.push_back({"stt", r.stt, {n, n, n}});
  if (p.order >= 2 && !r.d2xf_dz2.empty()) parts.push_back({"d2xf_dz2", r.d2xf_dz2, {n, w, w}});
  for (const Part& part : parts) {
    std::size_t expected = 1;
    for (std::size_t e : part.extents) expected *= e;
    if (!r.ok() && part.values.empty()) continue;
    if (part.values.size() != expected) {
      throw Error(ErrorKind::plugin,
                  fmt::format("backend '{}' returned {} values of {} for model '{}' at order {}, but {} were expected "
                              "({}); the backend is broken",
                              b.name(), part.values.size(), part.name, d.name(), p.order, expected,
                              fmt::join(part.extents, " x ")));
    }
    for (std::size_t i = 0; i < expected; ++i) {
      if (!std::isfinite(part.values[i])) {
        const std::string what =
            fmt::format("{}: the propagation from t = {:.17g} to tf = {:.17g} gave a non-finite {} entry {} = {}",
                        b.name(), p.t0, p.tf, part.name, entry_name(i, part.extents), part.values[i]);
        if (r.ok()) {
          r.status = IntegrationStatus::non_finite;
          r.message = what;
        }
        for (std::vector<double>* v : {&r.xf, &r.stm, &r.stt, &r.dxf_du, &r.dxf_dp, &r.d2xf_dz2})
          if (v != &r.xf || part.name == std::string("xf")) v->clear();
        return;
      }
    }
  }
}

}  // namespace

void validate(const Dynamics& d, const SensitivityBackend& b, const Problem& p) {
  const int n = d.state_dim();
  const int m = d.control_dim();
  if (static_cast<int>(p.x0.size()) != n) {
    throw Error(ErrorKind::invalid_input,
                fmt::format("model '{}' has a state of {} components, but {} were given", d.name(), n, p.x0.size()));
  }
  if (static_cast<int>(p.u.size()) != m) {
    if (m == 0) {
      throw Error(ErrorKind::invalid_input,
                  fmt::format("model '{}' has no controls, but {} control values were given", d.name(), p.u.size()));
    }
    throw Error(ErrorKind::invalid_input,
                fmt::format("model '{}' has {} controls, but {} were given", d.name(), m, p.u.size()));
  }
  check_finite(p.x0, "initial state");
  check_finite(p.u, "control");
  const auto specs = d.parameter_specs();
  if (!p.params.empty()) {
    if (p.params.size() != specs.size()) {
      throw Error(ErrorKind::invalid_input,
                  fmt::format("model '{}' has {} parameters, but {} parameter values were given (leave them empty "
                              "for the defaults)",
                              d.name(), specs.size(), p.params.size()));
    }
    for (std::size_t i = 0; i < specs.size(); ++i) check_parameter(d, static_cast<int>(i), p.params[i]);
  }
  if (!p.wrt.empty()) {
    const std::vector<int> idx = wrt_indices(d, p);  // names each one that does not exist
    for (std::size_t i = 0; i < idx.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (idx[i] == idx[j])
          throw Error(ErrorKind::invalid_input, fmt::format("parameter '{}' is named twice in wrt", p.wrt[i]));
    if (!d.parameter_derivatives()) {
      throw Error(ErrorKind::unsupported,
                  fmt::format("model '{}' takes its parameters as double only, so it has no derivatives with respect "
                              "to '{}'; write its rhs as template <class T, class P> ... const P* p (sens/model.hpp)",
                              d.name(), p.wrt[0]));
    }
    if (!b.info().parameters) {
      throw Error(ErrorKind::unsupported,
                  fmt::format("backend '{}' does not compute derivatives with respect to parameters (wrt)", b.name()));
    }
  }
  if (!p.times.empty()) {
    if (!b.info().times)
      throw Error(ErrorKind::unsupported,
                  fmt::format("backend '{}' does not give outputs along the way (times)", b.name()));
    const double dir = p.tf >= p.t0 ? 1.0 : -1.0;
    for (std::size_t k = 0; k < p.times.size(); ++k) {
      const double t = p.times[k];
      if (!std::isfinite(t) || dir * (t - p.t0) < 0.0 || dir * (t - p.tf) > 0.0) {
        throw Error(ErrorKind::invalid_input,
                    fmt::format("output time {} ({}) must lie between t0 = {} and tf = {}", k, t, p.t0, p.tf));
      }
      if (k > 0 && !(dir * (t - p.times[k - 1]) > 0.0)) {
        throw Error(ErrorKind::invalid_input,
                    fmt::format("output times must run from t0 towards tf without repeating, but time {} ({}) "
                                "follows {}",
                                k, t, p.times[k - 1]));
      }
    }
  }
  if (!std::isfinite(p.t0))
    throw Error(ErrorKind::invalid_input, fmt::format("t0 must be finite, but a value of {} was given", p.t0));
  if (!std::isfinite(p.tf))
    throw Error(ErrorKind::invalid_input, fmt::format("tf must be finite, but a value of {} was given", p.tf));
  check_integrator_options(p.integrator);
  if (p.order < 0 || p.order > 2) {
    throw Error(ErrorKind::invalid_input, fmt::format("order must be 0, 1 or 2, but a value of {} was given", p.order));
  }
  if (!b.computes(p.order)) {
    throw Error(ErrorKind::unsupported, fmt::format("backend '{}' does not compute order {}; it supports order {}",
                                                    b.name(), p.order, fmt::join(b.orders(), ", ")));
  }
}

namespace {

// Problem::params resolved: the model's defaults for an empty list.
const Problem& resolved(const Dynamics& d, const Problem& p, Problem& storage) {
  if (!p.params.empty() || d.parameter_specs().empty()) return p;
  storage = p;
  storage.params = default_parameters(d);
  return storage;
}

Result failed_result(const Dynamics& d, const Problem& p, const IntegrationError& e) {
  Result r = make_result(d, p);
  r.status = e.status();
  r.message = e.what();
  r.t_end = e.t_end();
  return r;
}

// Calls f(), a call into the backend. A backend is untrusted code: anything it throws that is not
// a sens::Error (std::bad_alloc aside) becomes one that names it (`where`: which of its methods),
// instead of terminating the host.
template <class F>
decltype(auto) guarded(const SensitivityBackend& b, const char* where, F&& f) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(ErrorKind::plugin, fmt::format("backend '{}' failed{}: {}", b.name(), where, e.what()));
  } catch (...) {
    throw Error(ErrorKind::plugin, fmt::format("backend '{}' threw something that is not an exception", b.name()));
  }
}

// Runs `run` (the backend's method, called from a friend of SensitivityBackend) for one checked
// and resolved problem and checks what it returns.
template <class Run>
Result run_checked(const Dynamics& d, const SensitivityBackend& b, const Problem& p, Run&& run) {
  guarded(b, " while preparing", [&] { b.prepare(d, p); });  // outside Result::seconds
  const auto start = std::chrono::steady_clock::now();
  Result r;
  try {
    r = guarded(b, "", [&] { return run(p); });
  } catch (const IntegrationError& e) {  // a numerical outcome without a partial result
    r = failed_result(d, p, e);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.ok()) r.t_end = p.tf;
  check_result(b, d, p, r);
  return r;
}

// Says "stop" to every row in flight once the batch is cancelled.
class CancelFlag final : public Monitor {
 public:
  explicit CancelFlag(const std::atomic<bool>& cancelled) : m_cancelled(cancelled) {}
  bool progress(double, double, double, long) override { return !m_cancelled.load(std::memory_order_relaxed); }

 private:
  const std::atomic<bool>& m_cancelled;
};

}  // namespace

Result propagate(const Dynamics& d, const SensitivityBackend& b, const Problem& p) {
  validate(d, b, p);
  Problem storage;
  return run_checked(d, b, resolved(d, p, storage), [&](const Problem& q) { return b.run(d, q); });
}

std::vector<Result> propagate_batch(const Dynamics& d, const SensitivityBackend& b, std::span<const Problem> problems,
                                    const BatchOptions& options) {
  const std::size_t total = problems.size();
  if (options.threads < 0)
    throw Error(ErrorKind::invalid_input,
                fmt::format("batch: threads = {}; expected 0 (all cores) or more", options.threads));
  // Every row is checked before any work, so that a bad row 999 does not cost 998 propagations.
  std::vector<Problem> rows(problems.begin(), problems.end());
  for (std::size_t i = 0; i < total; ++i) {
    if (rows[i].monitor)
      throw Error(ErrorKind::invalid_input,
                  fmt::format("batch row {}: Problem::monitor must be null in a batch (BatchOptions::progress "
                              "reports and cancels a batch)",
                              i));
    try {
      validate(d, b, rows[i]);
    } catch (const Error& e) {
      throw Error(e.kind(), fmt::format("batch row {}: {}", i, e.what()));
    }
    if (rows[i].params.empty() && !d.parameter_specs().empty()) rows[i].params = default_parameters(d);
  }
  std::vector<Result> results;
  if (total == 0) return results;

  // The backend's own batch method (the GPU's one trajectory per thread), if it has one for these.
  {
    guarded(b, " while preparing", [&] { b.prepare(d, rows.front()); });  // outside the rows' seconds
    const auto start = std::chrono::steady_clock::now();
    std::vector<Result> own;
    const bool done = guarded(b, " in its batch method", [&] { return b.run_batch(d, rows, own); });
    if (done) {
      if (own.size() != total)
        throw Error(ErrorKind::plugin,
                    fmt::format("backend '{}' returned {} results for a batch of {}", b.name(), own.size(), total));
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      for (std::size_t i = 0; i < total; ++i) {
        if (own[i].ok()) own[i].t_end = rows[i].tf;
        if (own[i].seconds == 0.0) own[i].seconds = seconds / static_cast<double>(total);
        try {
          check_result(b, d, rows[i], own[i]);
        } catch (const Error& e) {
          throw Error(e.kind(), fmt::format("batch row {}: {}", i, e.what()));
        }
      }
      if (options.progress) (void)options.progress(total, total);
      return own;
    }
  }

  // CPU threads, each taking the next row; one dynamics and one backend object serve them all.
  results.resize(total);
  std::size_t threads = options.threads > 0 ? static_cast<std::size_t>(options.threads)
                                            : std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, total);
  std::atomic<std::size_t> next{0}, finished{0};
  std::atomic<bool> cancelled{false}, failed{false};
  std::exception_ptr error;  // the first row that threw (bad backend output, out of memory)
  std::exception_ptr progress_error;
  std::size_t error_row = 0;
  std::mutex error_mutex;
  CancelFlag cancel_monitor(cancelled);
  auto work = [&] {
    for (;;) {
      if (cancelled.load(std::memory_order_relaxed) || failed.load(std::memory_order_relaxed)) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= total) return;
      Problem& row = rows[i];
      row.monitor = &cancel_monitor;
      try {
        results[i] = run_checked(d, b, row, [&](const Problem& q) { return b.run(d, q); });
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) {
          error = std::current_exception();
          error_row = i;
        }
        failed.store(true);
        return;
      }
      finished.fetch_add(1, std::memory_order_release);
    }
  };
  {
    // Without a progress callback the calling thread is one of the workers; with one, it reports
    // (every 20 ms) while `threads` workers run.
    std::vector<std::jthread> pool;
    const std::size_t spawned = options.progress ? threads : threads - 1;
    pool.reserve(spawned);
    for (std::size_t k = 0; k < spawned; ++k) pool.emplace_back(work);
    if (!options.progress) {
      work();
    } else {
      // A callback that throws cancels the batch; its exception is rethrown once the workers stop.
      try {
        while (finished.load(std::memory_order_acquire) < total && !failed.load() && !cancelled.load()) {
          if (!options.progress(finished.load(std::memory_order_acquire), total)) cancelled.store(true);
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      } catch (...) {
        progress_error = std::current_exception();
        cancelled.store(true);
      }
    }
  }  // joins
  if (progress_error) std::rethrow_exception(progress_error);
  if (error) {
    try {
      std::rethrow_exception(error);
    } catch (const Error& e) {
      throw Error(e.kind(), fmt::format("batch row {}: {}", error_row, e.what()));
    }
  }
  if (options.progress && !cancelled.load()) (void)options.progress(total, total);
  // Rows never started (the batch was cancelled) say so; the others carry their own status.
  for (std::size_t i = 0; i < total; ++i) {
    if (results[i].n != 0) continue;
    IntegrationError never(IntegrationStatus::cancelled, rows[i].t0, "cancelled before this row started");
    results[i] = failed_result(d, rows[i], never);
  }
  return results;
}

SENS_END_NAMESPACE
