# Tests of the seed's per-step algorithm: `parallel` (always) and `cuda` (when CUDA is available;
# its GPU tests skip with a message where no device is present).
sens_add_test(test_parallel SOURCES test_parallel.cpp test_parallel_limits.cpp test_parallel_wide.cpp
              LIBRARIES sens_backend_impl_parallel sens_backend_impl_variational sens_backend_impl_dual
                        sens_backend_impl_hyperdual sens_stepwise)
if(SENS_HAVE_CUDA)
  sens_add_test(test_cuda SOURCES test_cuda.cpp
                LIBRARIES sens_backend_impl_cuda sens_backend_impl_parallel sens_backend_impl_variational
                          sens_backend_impl_dual sens_backend_impl_hyperdual sens_stepwise)
  # The GPU batch: NVRTC compiles of the batch kernel, its worker run on the CPU, the
  # host logic, and on a device the batch against dual / hyperdual row by row.
  sens_add_test(test_cuda_batch SOURCES test_cuda_batch.cpp
                LIBRARIES sens_backend_impl_cuda sens_backend_impl_dual sens_backend_impl_hyperdual fmt::fmt)
  target_include_directories(test_cuda_batch PRIVATE ${PROJECT_SOURCE_DIR}/backends/cuda/kernels)
endif()
