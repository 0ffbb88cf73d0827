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

// SENS_UNROLL: unroll the loop that follows completely (its trip count is a constant of at most
// 64). For the component loops of Dual<N> (dual.hpp): unrolled before GCC's scalar replacement of
// aggregates runs, a result such as dxdt[3] = k * x[0] goes straight into its destination;
// rolled, it was assembled in a stack temporary by stores of mixed widths and copied out with wide
// loads, each waiting on a failed store forward (most of the samples of a Dual<6> rhs). Measured
// (docs/integrator.md): dual and variational STM runs 0.69-0.72x the time. The operations and
// their order do not change. In hyper_dual.hpp only on the loops over rows and over the gradient:
// each row of the packed Hessian is then a loop of constant length that is vectorised without
// run-time trip counts (unrolled too, the rows are scalar code). GCC: `GCC unroll`; Clang, nvcc's
// device pass and NVRTC: `unroll`; nvcc's host pass and other compilers: nothing.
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

// SENS_HOST_CLONES: function multiversioning (GCC / Clang `target_clones`) on the few host
// functions where an STM or STT propagation spends its time: the stage loops over the flat double
// arrays of the derivative scalars (rk87_core.hpp, *_flat) and a model's rhs in a derivative
// scalar (model_adapter.hpp). Each is compiled for AVX-512F, AVX2 and the baseline x86-64, and the
// dynamic loader picks the copy for the CPU it runs on (an ifunc), so the default, portable build
// runs the vector width of the machine. The copies do the same IEEE operations in the same order
// (no contraction: -ffp-contract=off; no reassociation without fast-math), so the results are the
// same bits on every CPU; tests/backends/test_cpu_dispatch.cpp checks propagations against digests
// from a build without the copies. On where the build defines SENS_CPU_DISPATCH (the CMake option
// of that name, on by default where the compiler supports it); off under CUDA compilers and where
// the build targets AVX2 or more already (SENS_NATIVE).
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
