# Each backend is a static library (so tests can call it directly); plugins/ wraps each in a
# loadable shim. Backends see models only through sens::Dynamics.
function(sens_add_backend name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_library(sens_backend_impl_${name} STATIC ${ARG_SOURCES})
  target_include_directories(sens_backend_impl_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include)
  target_link_libraries(sens_backend_impl_${name} PUBLIC sens_core PRIVATE sens_flags ${ARG_LIBRARIES})
endfunction()


sens_add_backend(dual SOURCES dual/src/dual.cpp)
sens_add_backend(hyperdual SOURCES hyperdual/src/hyperdual.cpp)
# rhs=directional is the propagation of dual and hyperdual, compiled there once.
sens_add_backend(variational SOURCES variational/src/variational.cpp
                 LIBRARIES sens_backend_impl_dual sens_backend_impl_hyperdual)
sens_add_backend(finite_difference SOURCES finite_difference/src/finite_difference.cpp)
sens_add_backend(complex_step SOURCES complex_step/src/complex_step.cpp)
include(${CMAKE_CURRENT_SOURCE_DIR}/gpu_backends.cmake)
