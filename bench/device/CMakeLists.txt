# The seed's Tables 4 and 5 on the device host (bench/device/run.sh builds and runs it there).
add_executable(sens_table45 table45.cpp)
target_link_libraries(sens_table45 PRIVATE sens_core sens_models sens_in_tree sens_flags fmt::fmt
  sens_backend_impl_variational sens_backend_impl_parallel)
if(SENS_HAVE_CUDA)
  target_link_libraries(sens_table45 PRIVATE sens_backend_impl_cuda)
else()
  message(STATUS "sens: sens_table45 needs the cuda backend; not built")
  set_target_properties(sens_table45 PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
