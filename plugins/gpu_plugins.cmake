# Plugins of the seed's per-step algorithm (see backends/gpu_backends.cmake). Included from
# plugins/CMakeLists.txt.
sens_add_backend_plugin(parallel NAMESPACE sens::backends::parallel HEADER sens/backends/parallel.hpp
                        LIBRARIES sens_backend_impl_parallel)
if(SENS_HAVE_CUDA)
  sens_add_backend_plugin(cuda NAMESPACE sens::backends::cuda HEADER sens/backends/cuda.hpp
                          LIBRARIES sens_backend_impl_cuda)
endif()
