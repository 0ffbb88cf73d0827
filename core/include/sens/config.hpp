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

// SENS_HD_INLINE: SENS_HD inline, and always inlined by g++ / clang: the per-element folds of the
// stage combinations (integrator/stepper.hpp), which GCC's size heuristics would leave as calls.
#if defined(__CUDACC__) || defined(__CUDACC_RTC__)
#define SENS_HD_INLINE __host__ __device__ __forceinline__
#elif defined(__GNUC__)
#define SENS_HD_INLINE inline __attribute__((always_inline))
#else
#define SENS_HD_INLINE inline
#endif

// SENS_UNROLL: unroll the loop that follows completely (a constant trip count of at most 64); the
// operations and their order do not change. For the component loops of Dual<N> and the row loops
// of HyperDual<N>: unrolled, each result goes straight into its destination instead of a stack
// temporary (docs/integrators.md has the measurements).
#if defined(__CUDACC_RTC__) || defined(__CUDA_ARCH__)
#define SENS_UNROLL _Pragma("unroll")
#elif defined(__CUDACC__)
#define SENS_UNROLL
#elif defined(__clang__)
#define SENS_UNROLL _Pragma("unroll")
#elif defined(__GNUC__)
#define SENS_UNROLL _Pragma("GCC unroll 64")
#else
#define SENS_UNROLL
#endif

// SENS_HOST_CLONES: function multiversioning (GCC / Clang `target_clones`) on the host functions
// where an STM or STT propagation spends its time: the stage loops over the flat arrays of the
// derivative scalars (integrator/stepper.hpp) and a model's rhs in a derivative scalar
// (model_adapter.hpp). Each is compiled for AVX-512F, AVX2 and baseline x86-64, and the dynamic
// loader picks the copy for the CPU (an ifunc). The copies do the same IEEE operations in the same
// order (-ffp-contract=off, no fast-math), so the results are the same bits on every CPU
// (tests/backends/test_cpu_dispatch.cpp compares them with a build without the copies). Defined
// where the build defines SENS_CPU_DISPATCH (the CMake option); off under CUDA compilers and
// where the build targets AVX2 already (SENS_NATIVE).
#if defined(SENS_CPU_DISPATCH) && !defined(__CUDACC__) && !defined(__CUDACC_RTC__) && !defined(__AVX2__)
#define SENS_HOST_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
// The same, with every call inside the function inlined into each copy (GCC does not inline a
// baseline function into a copy for another instruction set by itself): for a model's rhs.
#define SENS_HOST_CLONES_FLAT __attribute__((target_clones("avx512f", "avx2", "default"), flatten))
#else
#define SENS_HOST_CLONES
#define SENS_HOST_CLONES_FLAT
#endif

// SENS_HOST_FLATTEN: every call inside the function inlined into it (GCC / Clang `flatten`): the
// model's compiled state integration (model_adapter.hpp), the integrator with the model's rhs
// in one function. Empty under CUDA compilers and other compilers.
#if defined(__GNUC__) && !defined(__CUDACC__) && !defined(__CUDACC_RTC__)
#define SENS_HOST_FLATTEN __attribute__((flatten))
#else
#define SENS_HOST_FLATTEN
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
