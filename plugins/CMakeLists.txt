# Every in-tree model and backend as a loadable plugin (sens-<kind>-<name>.so), built with the
# installed package's own functions (cmake/SensPlugins.cmake), which write each plugin's source
# themselves: there is no hand-written shim to rot, and what users get is what the tree uses.
set(SENS_PLUGIN_OUTPUT_DIRECTORY "${SENS_BUILD_PLUGIN_DIR}")
set(SENS_PLUGIN_LIBRARIES sens_flags)  # the tree's warnings (-Werror in CI) on the generated sources

set(sens_model_headers "${PROJECT_SOURCE_DIR}/models/include/sens/models")
set(sens_in_tree_models)
macro(sens_in_tree_model name header type)
  sens_add_model_plugin(${name} HEADER ${sens_model_headers}/${header} TYPE ${type})
  list(APPEND sens_in_tree_models ${name})
endmacro()
sens_in_tree_model(two_body two_body.hpp sens::models::TwoBody)
sens_in_tree_model(two_body_j2 two_body_j2.hpp sens::models::TwoBodyJ2)
sens_in_tree_model(cr3bp cr3bp.hpp sens::models::Cr3bp)
sens_in_tree_model(orbit_raising orbit_raising.hpp sens::models::OrbitRaising)
sens_in_tree_model(shuttle_reentry shuttle_reentry.hpp sens::models::ShuttleReentry)

sens_add_backend_plugin(variational NAMESPACE sens::backends::variational HEADER sens/backends/variational.hpp
                        LIBRARIES sens_backend_impl_variational)
sens_add_backend_plugin(dual NAMESPACE sens::backends::dual HEADER sens/backends/dual.hpp
                        LIBRARIES sens_backend_impl_dual)
sens_add_backend_plugin(hyperdual NAMESPACE sens::backends::hyperdual HEADER sens/backends/hyperdual.hpp
                        LIBRARIES sens_backend_impl_hyperdual)
sens_add_backend_plugin(finite-difference NAMESPACE sens::backends::finite_difference
                        HEADER sens/backends/finite_difference.hpp LIBRARIES sens_backend_impl_finite_difference)
sens_add_backend_plugin(complex-step NAMESPACE sens::backends::complex_step HEADER sens/backends/complex_step.hpp
                        LIBRARIES sens_backend_impl_complex_step)
include(${CMAKE_CURRENT_SOURCE_DIR}/gpu_plugins.cmake)

# The in-tree models and backends by name for the tests and the benchmarks (in_tree/in_tree.hpp):
# the models are the plugins above, compiled once and loaded at run time, the backends the
# implementation libraries; one list, and an unknown name is an error.
if(SENS_BUILD_TESTS OR SENS_BUILD_BENCH)
add_library(sens_in_tree STATIC in_tree/in_tree.cpp)
target_include_directories(sens_in_tree PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/in_tree/include)
string(REPLACE ";" "," sens_in_tree_model_list "${sens_in_tree_models}")
target_compile_definitions(sens_in_tree PRIVATE SENS_IN_TREE_MODELS="${sens_in_tree_model_list}"
                                               SENS_IN_TREE_PLUGIN_DIR="${SENS_BUILD_PLUGIN_DIR}"
                                               SENS_IN_TREE_CUDA=$<BOOL:${SENS_HAVE_CUDA}>)
target_link_libraries(sens_in_tree
  PUBLIC sens_core
  PRIVATE sens_flags fmt::fmt sens_backend_impl_variational sens_backend_impl_dual sens_backend_impl_hyperdual
          sens_backend_impl_finite_difference sens_backend_impl_complex_step sens_backend_impl_parallel
          $<$<BOOL:${SENS_HAVE_CUDA}>:sens_backend_impl_cuda>)
foreach(m ${sens_in_tree_models})
  add_dependencies(sens_in_tree sens_model_${m})
endforeach()
endif()
