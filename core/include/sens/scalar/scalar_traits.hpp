// sens: what generic code may ask about a scalar type, and the functions every scalar answers.
//
// The scalar families a model is instantiated for are double, std::complex<double> (complex
// step), Dual<N>, HyperDual<N> and HyperPair. ScalarTraits<S> says which one S is and how many
// derivative directions it carries; value(x) and real_part(x) give the plain-double value of any
// of them. ScalarTraits of any other type is an error (the primary template is not defined).
//
// The complex overloads are host only; the rest compiles under NVRTC too.
#pragma once

#include "sens/scalar/dual.hpp"
#include "sens/scalar/hyper_dual.hpp"
#include "sens/scalar/hyper_pair.hpp"

#ifndef __CUDACC_RTC__
#include <complex>
#endif

SENS_BEGIN_NAMESPACE

template <class S>
struct ScalarTraits;

template <>
struct ScalarTraits<double> {
  static constexpr int width = 0;  // derivative directions carried
  static constexpr int order = 0;  // highest derivative order carried
  static constexpr bool is_real = true;
  static constexpr bool is_complex = false;
  static constexpr bool is_dual = false;
  static constexpr bool is_hyper_dual = false;
  static constexpr bool is_hyper_pair = false;
};

template <int N>
struct ScalarTraits<Dual<N>> {
  static constexpr int width = N;
  static constexpr int order = 1;
  static constexpr bool is_real = false;
  static constexpr bool is_complex = false;
  static constexpr bool is_dual = true;
  static constexpr bool is_hyper_dual = false;
  static constexpr bool is_hyper_pair = false;
};

template <int N>
struct ScalarTraits<HyperDual<N>> {
  static constexpr int width = N;
  static constexpr int order = 2;
  static constexpr bool is_real = false;
  static constexpr bool is_complex = false;
  static constexpr bool is_dual = false;
  static constexpr bool is_hyper_dual = true;
  static constexpr bool is_hyper_pair = false;
};

template <>
struct ScalarTraits<HyperPair> {
  static constexpr int width = 2;  // the two seeds eps1, eps2
  static constexpr int order = 2;
  static constexpr bool is_real = false;
  static constexpr bool is_complex = false;
  static constexpr bool is_dual = false;
  static constexpr bool is_hyper_dual = false;
  static constexpr bool is_hyper_pair = true;
};

SENS_HD constexpr double value(double x) { return x; }

// Doubles in S when S is a sens scalar laid out as a plain array of doubles on which s * x and
// x + y (s a double) act part by part with exactly the double operations of the value part
// (std::complex<double>, Dual, HyperDual, HyperPair), else 0. Code that only forms such linear
// combinations (the Runge-Kutta stage sums) may then run on the flat double array: the same bits,
// one tight vectorisable loop instead of a loop over small structs and their temporaries.
template <class S>
struct FlatParts {
  static constexpr int value = 0;
};
template <int N>
struct FlatParts<Dual<N>> {
  static constexpr int value = 1 + N;
  static_assert(sizeof(Dual<N>) == value * sizeof(double), "Dual<N> must be a plain array of doubles");
};
template <int N>
struct FlatParts<HyperDual<N>> {
  static constexpr int value = 1 + N + N * (N + 1) / 2;
  static_assert(sizeof(HyperDual<N>) == value * sizeof(double), "HyperDual<N> must be a plain array of doubles");
};
template <>
struct FlatParts<HyperPair> {
  static constexpr int value = 4;
  static_assert(sizeof(HyperPair) == 4 * sizeof(double), "HyperPair must be a plain array of doubles");
};

#ifndef __CUDACC_RTC__

// The complex step carries its derivative in the imaginary part; width 0 because it is not a
// vector of directions (one direction per evaluation, read off as imag(f) / step).
template <>
struct ScalarTraits<std::complex<double>> {
  static constexpr int width = 0;
  static constexpr int order = 1;
  static constexpr bool is_real = false;
  static constexpr bool is_complex = true;
  static constexpr bool is_dual = false;
  static constexpr bool is_hyper_dual = false;
  static constexpr bool is_hyper_pair = false;
};

inline double value(const std::complex<double>& x) { return x.real(); }

template <>
struct FlatParts<std::complex<double>> {
  static constexpr int value = 2;  // std::complex<double> is array-compatible ([complex.numbers])
};

// True when both the real and the imaginary part are finite.
inline bool isfinite(const std::complex<double>& x) { return std::isfinite(x.real()) && std::isfinite(x.imag()); }

#endif  // __CUDACC_RTC__

// The plain-double value of any sens scalar.
template <class S>
SENS_HD constexpr double real_part(const S& x) {
  return value(x);
}

SENS_END_NAMESPACE
