# Benchmarks: see bench/README.md.
#
#   sens_accuracy_study     the derivative-accuracy study (issue 3); needs no Google Benchmark
#   sens_stepwise_bench     the per-step work of `parallel`, in state steps (issue 4)
#   sens_batch_driver       sens::propagate_batch timed from C++, for bench/python_batch_bench.py
#   sens_batch_bench        batch throughput vs threads, and the GPU batch beside it (issue 12)
#   sens_propagation_bench  the propagation benchmark (issues 2 and 3); only when Google Benchmark
#                           (Debian libbenchmark-dev) is found
#   sens_rhs_bench          one call of a model's rhs in Dual<6> / HyperDual<6>; the same condition
# They link the backend classes directly (no plugin loading).

add_executable(sens_accuracy_study accuracy_study.cpp)
target_link_libraries(sens_accuracy_study PRIVATE
  sens_core sens_models sens_in_tree sens_flags
  sens_backend_impl_dual sens_backend_impl_hyperdual sens_backend_impl_variational
  sens_backend_impl_finite_difference sens_backend_impl_complex_step)

# The quad-precision reference of docs/gpu.md "Accuracy" (GCC's __float128 and libquadmath).
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_LIBRARIES quadmath)
check_cxx_source_compiles("#include <quadmath.h>\nint main() { __float128 x = 2; return (int)sqrtq(x); }" SENS_HAVE_QUADMATH)
unset(CMAKE_REQUIRED_LIBRARIES)
if(SENS_HAVE_QUADMATH)
  add_executable(sens_fold_accuracy fold_accuracy.cpp)
  target_link_libraries(sens_fold_accuracy PRIVATE sens_core sens_models sens_stepwise sens_flags quadmath)
  # __float128 is a GNU extension: keep -Wpedantic's complaint about it out of this one program.
  target_compile_options(sens_fold_accuracy PRIVATE -Wno-pedantic)
else()
  message(STATUS "sens: no __float128 / libquadmath; sens_fold_accuracy is not built")
endif()

# The per-step work of `parallel` in state steps (stepwise maps, compose_map vs compose_map_fixed).
add_executable(sens_stepwise_bench stepwise_bench.cpp)
target_link_libraries(sens_stepwise_bench PRIVATE sens_core sens_models sens_in_tree sens_stepwise sens_flags
                      sens_backend_impl_variational)

# Batch throughput vs threads (issue 12), and the `cuda` batch beside it when the plugin loads and a
# GPU is present; loads the backends as plugins.
add_executable(sens_batch_bench batch_bench.cpp)
target_link_libraries(sens_batch_bench PRIVATE sens_core sens_flags)
get_property(sens_bench_plugins GLOBAL PROPERTY SENS_PLUGIN_TARGETS)
add_dependencies(sens_batch_bench ${sens_bench_plugins})

# STM error against the exact Kepler STM versus CPU time, with Boost.Odeint on the same axes
# (issue 14, item 5; bench/run_work_precision.sh makes the CSV and the plot).
add_executable(sens_work_precision work_precision.cpp)
target_link_libraries(sens_work_precision PRIVATE
  sens_core sens_models sens_in_tree sens_flags Boost::headers sens_backend_impl_variational sens_backend_impl_dual)
target_include_directories(sens_work_precision PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The C++ batch that bench/python_batch_bench.py measures the Python package against.
add_executable(sens_batch_driver batch_driver.cpp)
target_link_libraries(sens_batch_driver PRIVATE sens_core sens_flags)
set_target_properties(sens_batch_driver PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(sens_propagation_bench propagation_bench.cpp)
  target_link_libraries(sens_propagation_bench PRIVATE
    sens_core sens_models sens_in_tree sens_flags Boost::headers benchmark::benchmark
    sens_backend_impl_variational sens_backend_impl_dual sens_backend_impl_hyperdual
    sens_backend_impl_finite_difference sens_backend_impl_complex_step)
  # One call of a model's rhs in Dual<6> / HyperDual<6> (the scalars' loop structure, alone).
  add_executable(sens_rhs_bench rhs_bench.cpp)
  target_link_libraries(sens_rhs_bench PRIVATE sens_core sens_models sens_flags benchmark::benchmark)
else()
  message(STATUS "sens: Google Benchmark not found (Debian: libbenchmark-dev); sens_propagation_bench and sens_rhs_bench are not built")
endif()

# Other benchmark suites live in their own folders.
foreach(sub device ocp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
