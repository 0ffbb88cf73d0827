// sens: Eigen and standard-library integration of the dual and hyper-dual scalars (host only).
//
// With this header, Eigen::Matrix<Dual<N>, R, C> (and HyperDual<N>, HyperPair) works like a
// matrix of doubles: products, sums and reductions run on the scalar's own operators, and
// expressions mixing a double matrix or scalar with a dual one are allowed (ScalarBinaryOpTraits),
// the result being dual. std::numeric_limits of a dual type describes its value part, each limit
// returned as a constant of the type.
#pragma once

#ifdef __CUDACC_RTC__
#error "sens/scalar/eigen_support.hpp is host only"
#endif

#include <Eigen/Core>
#include <limits>

#include "sens/scalar/dual.hpp"
#include "sens/scalar/hyper_dual.hpp"
#include "sens/scalar/hyper_pair.hpp"

SENS_BEGIN_NAMESPACE
namespace detail {

// The NumTraits common to every sens scalar S with `parts` doubles, costed in double operations
// so that Eigen's unrolling and vectorisation heuristics see a big scalar.
template <class S, int Parts, int AddCostIn, int MulCostIn>
struct SensNumTraits {
  using Real = S;
  using NonInteger = S;
  using Nested = S;
  using Literal = S;

  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = Parts,
    AddCost = AddCostIn,
    MulCost = MulCostIn
  };

  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(1e-12); }
  static inline Real highest() { return Real(std::numeric_limits<double>::max()); }
  static inline Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static inline Real infinity() { return Real(std::numeric_limits<double>::infinity()); }
  static inline Real quiet_NaN() { return Real(std::numeric_limits<double>::quiet_NaN()); }
  static inline int digits() { return std::numeric_limits<double>::digits; }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
  static inline int min_exponent() { return std::numeric_limits<double>::min_exponent; }
  static inline int max_exponent() { return std::numeric_limits<double>::max_exponent; }
};

// std::numeric_limits of a sens scalar: the constants of double, each limit as a constant S.
template <class S>
struct SensNumericLimits : std::numeric_limits<double> {
  static constexpr S min() noexcept { return S(std::numeric_limits<double>::min()); }
  static constexpr S max() noexcept { return S(std::numeric_limits<double>::max()); }
  static constexpr S lowest() noexcept { return S(std::numeric_limits<double>::lowest()); }
  static constexpr S epsilon() noexcept { return S(std::numeric_limits<double>::epsilon()); }
  static constexpr S round_error() noexcept { return S(std::numeric_limits<double>::round_error()); }
  static constexpr S infinity() noexcept { return S(std::numeric_limits<double>::infinity()); }
  static constexpr S quiet_NaN() noexcept { return S(std::numeric_limits<double>::quiet_NaN()); }
  static constexpr S signaling_NaN() noexcept { return S(std::numeric_limits<double>::signaling_NaN()); }
  static constexpr S denorm_min() noexcept { return S(std::numeric_limits<double>::denorm_min()); }
};

}  // namespace detail
SENS_END_NAMESPACE

namespace Eigen {

// Dual<N>: N + 1 doubles; an add is N + 1 adds, a multiply 2N + 1 multiplies and N adds.
template <int N>
struct NumTraits<sens::Dual<N>> : sens::detail::SensNumTraits<sens::Dual<N>, N + 1, N + 1, 3 * N + 1> {};

// HyperDual<N>: 1 + N + N(N+1)/2 doubles; a multiply costs about 2 + 3N + 2N(N+1) operations.
template <int N>
struct NumTraits<sens::HyperDual<N>>
    : sens::detail::SensNumTraits<sens::HyperDual<N>, 1 + N + N*(N + 1) / 2, 1 + N + N*(N + 1) / 2,
                                  1 + 3 * N + 7 * N*(N + 1) / 2> {};

// HyperPair: 4 doubles; a multiply is 9 multiplies and 5 adds.
template <>
struct NumTraits<sens::HyperPair> : sens::detail::SensNumTraits<sens::HyperPair, 4, 4, 14> {};

// double op Dual and Dual op double give a Dual (and likewise for the other types), so that
// Matrix<double> * Dual, Dual * Matrix<double> and mixed coefficient-wise expressions compile.
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<sens::Dual<N>, double, BinaryOp> {
  typedef sens::Dual<N> ReturnType;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, sens::Dual<N>, BinaryOp> {
  typedef sens::Dual<N> ReturnType;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<sens::HyperDual<N>, double, BinaryOp> {
  typedef sens::HyperDual<N> ReturnType;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, sens::HyperDual<N>, BinaryOp> {
  typedef sens::HyperDual<N> ReturnType;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<sens::HyperPair, double, BinaryOp> {
  typedef sens::HyperPair ReturnType;
};
template <typename BinaryOp>
struct ScalarBinaryOpTraits<double, sens::HyperPair, BinaryOp> {
  typedef sens::HyperPair ReturnType;
};

}  // namespace Eigen

namespace std {

template <int N>
struct numeric_limits<sens::Dual<N>> : public sens::detail::SensNumericLimits<sens::Dual<N>> {};
template <int N>
struct numeric_limits<sens::HyperDual<N>> : public sens::detail::SensNumericLimits<sens::HyperDual<N>> {};
template <>
struct numeric_limits<sens::HyperPair> : public sens::detail::SensNumericLimits<sens::HyperPair> {};

}  // namespace std
