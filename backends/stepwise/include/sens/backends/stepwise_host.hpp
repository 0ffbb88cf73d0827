// sens: host-side pieces of the per-step algorithm (backends `parallel`, `cuda`, and the tests):
// the model's rhs through sens::Dynamics as the template callable of stepwise.hpp, per-step maps
// of recorded steps on the CPU (at a fixed width up to SENS_MAX_WIDTH, and at any width), a
// balanced-tree reducer that consumes maps in time order, and the Result of an extended map. The driver both backends
// run on is stepwise_driver.hpp.
#pragma once

#include <cstddef>
#include <sens/backends/stepwise.hpp>
#include <sens/dynamics.hpp>
#include <sens/integrator/methods.hpp>
#include <sens/scalar_family.hpp>
#include <sens/sensitivity/compose.hpp>
#include <vector>

SENS_BEGIN_NAMESPACE
namespace stepwise {

// f(t, x, u, dxdt) through the virtual Dynamics::rhs of the scalar S, with the parameters p bound
// (no allocation).
struct DynamicsRhs {
  const Dynamics& d;
  const double* p;
  template <class S>
  void operator()(double t, const S* x, const S* u, S* dxdt) const {
    d.rhs(t, x, u, p, dxdt);
  }
};

// The recorded mesh of a sub-trajectory: step j starts at t[j] from x[j*n .. j*n+n) with size h[j].
struct StepRecords {
  int n = 0;
  std::vector<double> t, h, x;
  [[nodiscard]] long size() const { return static_cast<long>(t.size()); }
  void clear() {
    t.clear();
    h.clear();
    x.clear();
  }
  void push(double tj, double hj, const double* xj) {
    t.push_back(tj);
    h.push_back(hj);
    x.insert(x.end(), xj, xj + n);
  }
};

// The tail hand-off test of `parallel` and `cuda` (option tail_nsub): true when the steps left
// from t_next to tf, estimated from the mean signed step of the `recorded` >= 1 steps since t0,
// are fewer than `horizon`.
inline bool fewer_steps_left_than(double t0, double tf, double t_next, long recorded, double horizon) {
  const double mean_h = (t_next - t0) / static_cast<double>(recorded);
  return mean_h != 0.0 && (tf - t_next) / mean_h < horizon;
}

// Per-step map of one recorded step of the method `method`, on the CPU, width W known at compile
// time.
template <int W>
void step_map_cpu(const Dynamics& d, int order, double t, double h, const double* x, const double* u, const double* p,
                  double* map_out, double* x_next = nullptr, Method method = Method::rk87) {
  DynamicsRhs f{d, p};
  const int n = d.state_dim(), w = n + d.control_dim();
  with_tableau(method, [&](auto tab) {
    using T = decltype(tab);
    if (order == 2) {
      step_map2<W, W, T>(f, n, w, t, h, x, u, map_out, x_next);
    } else {
      step_map1<W, W, T>(f, n, w, t, h, x, u, map_out, x_next);
    }
  });
}

// Per-step maps of recorded steps at any extended width w, on the CPU: the StepScratch overloads
// of step_map1/2 with W = SENS_MAX_WIDTH, which seed first-order blocks of SENS_MAX_WIDTH
// directions, or second-order pairs of half-blocks, when w exceeds it (sens/diff/seeds.hpp: the
// same bits per direction as one wide evaluation). The scratch lives on the heap, allocated once
// per object: one object per thread. The run-time-width path of `parallel` (w > SENS_MAX_WIDTH);
// below that step_map_cpu<W> keeps everything on the stack.
class RuntimeWidthStepMap {
 public:
  RuntimeWidthStepMap(const Dynamics& d, int order, Method method = Method::rk87)
      : m_d(d),
        m_order(order),
        m_method(method),
        m_n(d.state_dim()),
        m_w(d.state_dim() + d.control_dim()),
        m_d1(order == 2 ? 0 : scratch_size()),
        m_d2(order == 2 ? scratch_size() : 0) {}

  // The map of the step from (t, x) with size h (map_size(w, order) doubles to map_out) and,
  // when x_next != nullptr, its value part.
  void operator()(double t, double h, const double* x, const double* u, const double* p, double* map_out,
                  double* x_next = nullptr) {
    DynamicsRhs f{m_d, p};
    with_tableau(m_method, [&](auto tab) {
      using T = decltype(tab);
      if (m_order == 2) {
        step_map2<SENS_MAX_WIDTH, T>(f, m_n, m_w, t, h, x, u, map_out, x_next, carve<T>(m_d2));
      } else {
        step_map1<SENS_MAX_WIDTH, T>(f, m_n, m_w, t, h, x, u, map_out, x_next, carve<T>(m_d1));
      }
    });
  }

 private:
  // x (n), u (m), the stages (at most 16 n), the stage state (n) and the increment (n).
  [[nodiscard]] std::size_t scratch_size() const {
    return static_cast<std::size_t>((Verner98Tableau::stages + 3) * m_n + (m_w - m_n));
  }
  template <class T, class S>
  StepScratch<S> carve(std::vector<S>& buf) const {
    S* b = buf.data();
    return {b, b + m_n, b + m_w, b + m_w + T::stages * m_n, b + m_w + (T::stages + 1) * m_n};
  }

  const Dynamics& m_d;
  int m_order;
  Method m_method;
  int m_n, m_w;
  std::vector<Dual<SENS_MAX_WIDTH>> m_d1;
  std::vector<HyperDual<SENS_MAX_WIDTH>> m_d2;
};

// Balanced pairwise product of maps pushed in time order, with O(log count) storage: a binary
// counter of partial products (level L holds the product of 2^L consecutive maps). push() merges
// equal levels as they appear, so the tree is the balanced one of tree_product for a power-of-two
// count; finish() folds the remaining levels (newest later) and returns the product.
class TreeReducer {
 public:
  TreeReducer(int w, int order) : m_w(w), m_order(order), m_size(map_size(w, order)), m_tmp(m_size) {}

  // The map of the next segment in time.
  void push(const double* map) {
    int level = 0;
    std::vector<double> cur(map, map + m_size);
    while (!m_levels.empty() && m_levels.back().level == level) {
      compose_map(m_w, m_order, cur.data(), m_levels.back().map.data(), m_tmp.data());
      cur.swap(m_tmp);
      m_levels.pop_back();
      ++level;
    }
    m_levels.push_back({level, std::move(cur)});
    ++m_count;
  }
  [[nodiscard]] long count() const { return m_count; }

  // The product of everything pushed (identity if nothing was); resets the reducer.
  std::vector<double> finish() {
    std::vector<double> acc(m_size);
    if (m_levels.empty()) {
      identity_map(m_w, m_order, acc.data());
      return acc;
    }
    acc = std::move(m_levels.back().map);
    m_levels.pop_back();
    while (!m_levels.empty()) {  // acc is later than every remaining level
      compose_map(m_w, m_order, acc.data(), m_levels.back().map.data(), m_tmp.data());
      acc.swap(m_tmp);
      m_levels.pop_back();
    }
    m_count = 0;
    return acc;
  }

 private:
  struct Level {
    int level;
    std::vector<double> map;
  };
  int m_w, m_order, m_size;
  std::vector<double> m_tmp;
  std::vector<Level> m_levels;
  long m_count = 0;
};

// Balanced product of `count` maps stored contiguously in time order (maps + k * map_size).
inline std::vector<double> tree_reduce(int w, int order, const double* maps, long count) {
  TreeReducer r(w, order);
  const int ms = map_size(w, order);
  for (long k = 0; k < count; ++k) r.push(maps + k * ms);
  return r.finish();
}

// Copies an extended map (dimension w = n + m, D form) into a Result's stm (I + D), dxf_du and stt.
template <class ResultT>
void extract_result(int n, int m, int order, const double* map, ResultT& r) {
  const int w = n + m;
  r.stm.resize(static_cast<std::size_t>(n) * n);
  r.dxf_du.resize(static_cast<std::size_t>(n) * m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) r.stm[i * n + j] = (i == j ? 1.0 : 0.0) + map[i * w + j];  // phi = I + D
    for (int j = 0; j < m; ++j) r.dxf_du[i * m + j] = map[i * w + n + j];
  }
  if (order == 2) {
    const double* psi = map + w * w;
    r.stt.resize(static_cast<std::size_t>(n) * n * n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) r.stt[(i * n + j) * n + k] = psi[(i * w + j) * w + k];
  }
}

}  // namespace stepwise
SENS_END_NAMESPACE
