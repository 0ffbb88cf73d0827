// Test oracle: the chain rule of the GPU paper (Eq. 4, 5) in its textbook form, on full maps
// phi = dF/dx (not the D = phi - I form the product code uses, sens/sensitivity/compose.hpp), with
// sequential and balanced-tree products. The tests check the engine's products against it.
//
// For the flow x(t_b) = F_b(x(t_a)) over [t_a, t_b] write phi_b = dF_b/dx (n x n) and
// psi_b = d^2 F_b / dx^2 (n x n x n); likewise phi_a, psi_a for an earlier segment. The map of the
// concatenation (a first, then b) follows from the chain rule (seed paper, Arora, Russell and Vuduc,
// "Fast sensitivity computations for trajectory optimization", Eq. 4 and Eq. 5):
//
//   phi_ij  = sum_l  phi_b_il phi_a_lj                                                   (Eq. 4)
//   psi_ijk = sum_l  phi_b_il psi_a_ljk  +  sum_{l,m} psi_b_ilm phi_a_lj phi_a_mk        (Eq. 5)
//
// so that the per-step maps, computed in parallel once the state trajectory is known, reduce to
// the map of the whole trajectory; the reduction is associative, hence can be done as a tree.
//
// Storage: dense and row-major, phi[i*n + j] = d x_i / d x0_j and
// psi[i*n*n + j*n + k] = d^2 x_i / d x0_j d x0_k (symmetric in j, k for a smooth flow).
#pragma once

#include <sens/config.hpp>

SENS_BEGIN_NAMESPACE

// phi_out = phi_b * phi_a (Eq. 4): the STM of "a first, then b". n^3 multiply-adds. phi_out must
// not alias an input.
inline void compose_stm(int n, const double* phi_b, const double* phi_a, double* phi_out) {
  for (int i = 0; i < n; ++i) {
    double* __restrict__ out = phi_out + i * n;
    for (int j = 0; j < n; ++j) out[j] = 0.0;
    for (int l = 0; l < n; ++l) {
      const double b = phi_b[i * n + l];
      const double* __restrict__ a = phi_a + l * n;
      for (int j = 0; j < n; ++j) out[j] += b * a[j];
    }
  }
}

// STM and STT of "a first, then b" (Eq. 4 and Eq. 5). No output may alias an input.
//
// The double sum of Eq. 5 is done in two contractions per output slab i, O(n^4) in total instead
// of O(n^5):  W_lk = sum_m psi_b_ilm phi_a_mk  (W = psi_b_i phi_a), then
// sum_l phi_a_lj W_lk = (phi_a^T W)_jk. W lives in phi_out, which is computed last, so no scratch
// memory is needed. Cost: 3 n^4 + n^3 multiply-adds.
inline void compose_stt(int n, const double* phi_b, const double* psi_b, const double* phi_a, const double* psi_a,
                        double* phi_out, double* psi_out) {
  const int nn = n * n;
  {
    double* __restrict__ w = phi_out;  // scratch W, n x n (scoped: phi_out is written below)
    for (int i = 0; i < n; ++i) {
      const double* psi_bi = psi_b + i * nn;
      for (int l = 0; l < n; ++l) {
        double* __restrict__ wl = w + l * n;
        for (int k = 0; k < n; ++k) wl[k] = 0.0;
        for (int m = 0; m < n; ++m) {
          const double s = psi_bi[l * n + m];
          const double* __restrict__ am = phi_a + m * n;
          for (int k = 0; k < n; ++k) wl[k] += s * am[k];
        }
      }
      for (int j = 0; j < n; ++j) {
        double* __restrict__ out = psi_out + i * nn + j * n;
        for (int k = 0; k < n; ++k) out[k] = 0.0;
        for (int l = 0; l < n; ++l) {
          const double bl = phi_b[i * n + l];   // first term of Eq. 5
          const double alj = phi_a[l * n + j];  // second term
          const double* __restrict__ psi_alj = psi_a + l * nn + j * n;
          const double* __restrict__ wl = w + l * n;
          for (int k = 0; k < n; ++k) out[k] += bl * psi_alj[k] + alj * wl[k];
        }
      }
    }
  }
  compose_stm(n, phi_b, phi_a, phi_out);
}

SENS_END_NAMESPACE

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

SENS_BEGIN_NAMESPACE

// The sensitivity map of one trajectory segment: its STM (order 1) or STM and STT (order 2).
struct SensitivityMap {
  int n = 0;
  int order = 1;            // 1: phi only (psi empty); 2: phi and psi
  std::vector<double> phi;  // n*n, row-major
  std::vector<double> psi;  // n*n*n for order 2, empty for order 1

  // The map of a zero-length segment: phi = I, psi = 0.
  static SensitivityMap identity(int n, int order);
};

namespace detail {

inline std::string map_shape(const SensitivityMap& m) {
  return "(n = " + std::to_string(m.n) + ", order = " + std::to_string(m.order) +
         ", phi.size() = " + std::to_string(m.phi.size()) + ", psi.size() = " + std::to_string(m.psi.size()) + ")";
}

// Throws std::invalid_argument unless m is a well-formed map; `what` names it in the message.
inline void check_map(const SensitivityMap& m, const char* where, const std::string& what) {
  const std::size_t n = m.n > 0 ? static_cast<std::size_t>(m.n) : 0;
  const bool ok = m.n >= 1 && (m.order == 1 || m.order == 2) && m.phi.size() == n * n &&
                  m.psi.size() == (m.order == 2 ? n * n * n : 0);
  if (!ok)
    throw std::invalid_argument(std::string(where) + ": " + what +
                                " is malformed: expected n >= 1, order 1 or 2, phi.size() = n^2 and psi.size() = n^3 "
                                "(order 2) or 0 (order 1), but got " +
                                map_shape(m));
}

}  // namespace detail

inline SensitivityMap SensitivityMap::identity(int n, int order) {
  if (n < 1)
    throw std::invalid_argument("sens::SensitivityMap::identity: n must be >= 1, but a value of " + std::to_string(n) +
                                " was detected instead");
  if (order != 1 && order != 2)
    throw std::invalid_argument("sens::SensitivityMap::identity: order must be in the [1, 2] range, but a value of " +
                                std::to_string(order) + " was detected instead");
  SensitivityMap m;
  m.n = n;
  m.order = order;
  const std::size_t un = static_cast<std::size_t>(n);
  m.phi.assign(un * un, 0.0);
  for (std::size_t i = 0; i < un; ++i) m.phi[i * un + i] = 1.0;
  if (order == 2) m.psi.assign(un * un * un, 0.0);
  return m;
}

// out = later o earlier, reusing out's storage (no allocation once out has the right size).
// out must be a different object from both inputs. Inputs are checked (same n and order).
inline void compose_into(const SensitivityMap& later, const SensitivityMap& earlier, SensitivityMap& out) {
  detail::check_map(later, "sens::compose", "the later map");
  detail::check_map(earlier, "sens::compose", "the earlier map");
  if (later.n != earlier.n || later.order != earlier.order)
    throw std::invalid_argument(
        "sens::compose: the maps must have the same dimension and order, but the later map is " +
        detail::map_shape(later) + " and the earlier map is " + detail::map_shape(earlier));
  if (&out == &later || &out == &earlier)
    throw std::invalid_argument("sens::compose_into: out must not be one of the inputs");
  const std::size_t n = static_cast<std::size_t>(later.n);
  out.n = later.n;
  out.order = later.order;
  out.phi.resize(n * n);
  if (later.order == 2) {
    out.psi.resize(n * n * n);
    compose_stt(later.n, later.phi.data(), later.psi.data(), earlier.phi.data(), earlier.psi.data(), out.phi.data(),
                out.psi.data());
  } else {
    out.psi.clear();
    compose_stm(later.n, later.phi.data(), earlier.phi.data(), out.phi.data());
  }
}

// The map of "earlier, then later".
inline SensitivityMap compose(const SensitivityMap& later, const SensitivityMap& earlier) {
  SensitivityMap out;
  compose_into(later, earlier, out);
  return out;
}

namespace detail {
inline void check_sequence(const std::vector<SensitivityMap>& maps, const char* where) {
  if (maps.empty()) throw std::invalid_argument(std::string(where) + ": the sequence of maps is empty");
  for (std::size_t k = 0; k < maps.size(); ++k) {
    check_map(maps[k], where, "map " + std::to_string(k));
    if (maps[k].n != maps[0].n || maps[k].order != maps[0].order)
      throw std::invalid_argument(std::string(where) +
                                  ": all maps must have the same dimension and order, but map 0 is " +
                                  map_shape(maps[0]) + " and map " + std::to_string(k) + " is " + map_shape(maps[k]));
  }
}
}  // namespace detail

// maps[m-1] o ... o maps[1] o maps[0], left to right in time, composed one by one.
inline SensitivityMap sequential_product(const std::vector<SensitivityMap>& maps_in_time_order) {
  detail::check_sequence(maps_in_time_order, "sens::sequential_product");
  SensitivityMap acc = maps_in_time_order[0], tmp;
  for (std::size_t k = 1; k < maps_in_time_order.size(); ++k) {
    compose_into(maps_in_time_order[k], acc, tmp);
    std::swap(acc, tmp);
  }
  return acc;
}

// The same product as a balanced pairwise tree: each level composes neighbours (2k+1) o (2k), an odd
// last map is carried up unchanged. Same result as sequential_product up to rounding (composition
// is associative); log2(m) levels, each of which could run in parallel.
inline SensitivityMap tree_product(const std::vector<SensitivityMap>& maps_in_time_order) {
  detail::check_sequence(maps_in_time_order, "sens::tree_product");
  std::vector<SensitivityMap> level = maps_in_time_order;
  SensitivityMap tmp;
  while (level.size() > 1) {
    std::size_t kept = 0;
    std::size_t i = 0;
    for (; i + 1 < level.size(); i += 2) {
      compose_into(level[i + 1], level[i], tmp);
      std::swap(level[kept++], tmp);  // level[kept] (kept <= i) is consumed; its storage is reused
    }
    if (i < level.size()) std::swap(level[kept++], level[i]);
    level.resize(kept);
  }
  return std::move(level[0]);
}

SENS_END_NAMESPACE
