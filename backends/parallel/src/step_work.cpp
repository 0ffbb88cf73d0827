#include "step_work.hpp"

#include <algorithm>
#include <sens/backends/stepwise_host.hpp>
#include <sens/scalar_family.hpp>
#include <sens/sensitivity/compose.hpp>
#include <utility>

SENS_BEGIN_NAMESPACE
namespace backends::parallel {

namespace {

// The per-step map of one record; W = 0: any width, with heap scratch (one object per call of
// the work functions, i.e. per sub-trajectory and thread).
template <int W>
struct StepMapOf {
  const Dynamics& d;
  int order;
  Method method;
  StepMapOf(const Dynamics& dyn, int ord, Method m) : d(dyn), order(ord), method(m) {}
  void operator()(double t, double h, const double* x, const double* u, const double* p, double* out) const {
    stepwise::step_map_cpu<W>(d, order, t, h, x, u, p, out, nullptr, method);
  }
};
template <>
struct StepMapOf<0> : stepwise::RuntimeWidthStepMap {
  using stepwise::RuntimeWidthStepMap::RuntimeWidthStepMap;
};

template <int W>  // 0: the width at run time
class Work final : public StepWork {
 public:
  Work(const Dynamics& d, const double* u, const double* p, int order, Method method)
      : m_d(d),
        m_u(u),
        m_p(p),
        m_method(method),
        m_order(order),
        m_n(d.state_dim()),
        m_w(d.state_dim() + d.control_dim()),
        m_ms(sens::map_size(m_w, order)) {}

  bool chunk_maps(const double* rec, long count, int chunk, std::vector<double>& out,
                  const std::atomic<bool>& stop) const override {
    StepMapOf<W> step_map(m_d, m_order, m_method);
    auto map_of = [&](long j, double* to) {
      const double* r = rec + j * (m_n + 2);
      step_map(r[0], r[1], r + 2, m_u, m_p, to);
    };
    if (chunk <= 1) {
      out.resize(static_cast<std::size_t>(count) * m_ms);
      for (long j = 0; j < count; ++j) {
        if (stop.load(std::memory_order_relaxed)) return false;
        map_of(j, out.data() + j * m_ms);
      }
      return true;
    }
    const long nchunks = (count + chunk - 1) / chunk;
    out.resize(static_cast<std::size_t>(nchunks) * m_ms);
    std::vector<double> work(3 * static_cast<std::size_t>(m_ms));
    double* map = work.data();
    for (long c = 0; c < nchunks; ++c) {
      if (stop.load(std::memory_order_relaxed)) return false;
      const long first = c * chunk, last = std::min<long>(first + chunk, count);
      double* acc = work.data() + m_ms;
      double* next = work.data() + 2 * m_ms;
      map_of(first, acc);
      for (long j = first + 1; j < last; ++j) {  // acc = map_j o acc
        map_of(j, map);
        compose(map, acc, next);
        std::swap(acc, next);
      }
      std::copy(acc, acc + m_ms, out.data() + c * m_ms);
    }
    return true;
  }

  bool tree_map(const double* rec, long count, std::vector<double>& out, const std::atomic<bool>& stop) const override {
    StepMapOf<W> step_map(m_d, m_order, m_method);
    stepwise::TreeReducer red(m_w, m_order);
    std::vector<double> map(static_cast<std::size_t>(m_ms));
    for (long j = 0; j < count; ++j) {
      if (stop.load(std::memory_order_relaxed)) return false;
      const double* r = rec + j * (m_n + 2);
      step_map(r[0], r[1], r + 2, m_u, m_p, map.data());
      red.push(map.data());
    }
    out = red.finish();
    return true;
  }

  void fold(std::vector<double>& acc, std::vector<double>& tmp, const double* maps, long count) const override {
    for (long j = 0; j < count; ++j) {  // acc = map_j o acc, strictly in time order
      compose(maps + j * m_ms, acc.data(), tmp.data());
      acc.swap(tmp);
    }
  }

 private:
  void compose(const double* later, const double* earlier, double* out) const {
    if constexpr (W > 0) {
      sens::compose_map_fixed<W>(m_order, later, earlier, out);
    } else {
      sens::compose_map(m_w, m_order, later, earlier, out);
    }
  }

  const Dynamics& m_d;
  const double* m_u;
  const double* m_p;
  Method m_method;
  int m_order, m_n, m_w, m_ms;
};

}  // namespace

std::unique_ptr<StepWork> make_step_work(const Dynamics& d, const double* u, const double* p, int order,
                                         Method method) {
  const int w = d.state_dim() + d.control_dim();
  if (w > SENS_MAX_WIDTH) return std::make_unique<Work<0>>(d, u, p, order, method);
  return dispatch_width(w, [&](auto width) -> std::unique_ptr<StepWork> {
    return std::make_unique<Work<decltype(width)::value>>(d, u, p, order, method);
  });
}

}  // namespace backends::parallel
SENS_END_NAMESPACE
