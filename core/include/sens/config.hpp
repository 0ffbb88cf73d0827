// sens: build-wide macros shared by host code (g++), nvcc and NVRTC.
//
// This header must stay includable by NVRTC, which has no host standard library: no #include of
// any standard header here.
#pragma once

#include <sens/version.hpp>

// SENS_HD marks maths that runs on the host and on the GPU. It expands to __host__ __device__
// under a CUDA compiler (nvcc or NVRTC) and to nothing under g++, so one source of maths serves
// both (the same idea as Eigen's EIGEN_DEVICE_FUNC).
#if defined(__CUDACC__) || defined(__CUDACC_RTC__)
#define SENS_HD __host__ __device__
#else
#define SENS_HD
#endif

// SENS_HD_INLINE: SENS_HD inline, and always inlined by g++ / clang. For the per-element folds of
// the integrator's stage combinations (rk87_core.hpp), which GCC's size heuristics otherwise
// leave as a call per element, which then also keeps the loop around them from vectorising.
#if defined(__CUDACC__) || defined(__CUDACC_RTC__)
#define SENS_HD_INLINE __host__ __device__ __forceinline__
#elif defined(__GNUC__)
#define SENS_HD_INLINE inline __attribute__((always_inline))
#else
#define SENS_HD_INLINE inline
#endif

// Every public declaration lives in the inline namespace sens::v<ABI> (see version.hpp).
#define SENS_BEGIN_NAMESPACE \
  namespace sens {           \
  inline namespace SENS_ABI_NAMESPACE {
#define SENS_END_NAMESPACE \
  }                        \
  }

// Largest number of derivative directions of the closed family of dual and hyper-dual scalars
// that every model is compiled for. Derivatives with respect to more inputs are computed in
// blocks of at most this many directions (sens/diff/seeds.hpp).
#define SENS_MAX_WIDTH 8
