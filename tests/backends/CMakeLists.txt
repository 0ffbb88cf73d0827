# Cross-validation of every derivative backend on every model against `variational`, plus the
# finite-difference convergence orders, complex-step step independence, hyper-dual pairs = vector,
# control sensitivities and mesh identity.
sens_add_test(test_backends SOURCES test_backend_agreement.cpp test_backend_properties.cpp test_parameter_sensitivities.cpp test_output_times.cpp
                      test_wide_models.cpp test_methods.cpp test_cpu_dispatch.cpp test_compiled_state.cpp
                      test_rhs_evaluations.cpp
              LIBRARIES sens_backend_impl_variational sens_backend_impl_dual sens_backend_impl_hyperdual
                        sens_backend_impl_finite_difference sens_backend_impl_complex_step)

# The baseline of the CpuDispatch test: the two_body and shuttle_reentry models and the dual,
# hyperdual and variational backends compiled again WITHOUT the per-CPU copies (SENS_CPU_DISPATCH
# undefined), as plugins in a folder of their own. The test loads them beside the in-tree ones in
# one process and requires the same bits. Hidden visibility and --exclude-libs keep each copy's
# templates inside its own plugin.
if(SENS_CPU_DISPATCH_ACTIVE)
  set(sens_baseline_dir "${CMAKE_CURRENT_BINARY_DIR}/baseline_plugins")
  set(sens_baseline_plugins)
  function(sens_baseline_plugin kind name)
    string(REPLACE "-" "_" target "sens_baseline_${kind}_${name}")
    add_library(${target} MODULE "${CMAKE_BINARY_DIR}/plugins/${kind}s/${name}.cpp" ${ARGN})
    target_link_libraries(${target} PRIVATE sens_core sens_models sens_flags)
    foreach(b variational dual hyperdual)
      target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/backends/${b}/include)
    endforeach()
    target_compile_options(${target} PRIVATE -USENS_CPU_DISPATCH)
    set_target_properties(${target} PROPERTIES PREFIX "" SUFFIX ".so" OUTPUT_NAME "sens-${kind}-${name}"
                          LIBRARY_OUTPUT_DIRECTORY "${sens_baseline_dir}" CXX_VISIBILITY_PRESET hidden
                          VISIBILITY_INLINES_HIDDEN ON BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
    set(sens_baseline_plugins ${sens_baseline_plugins} ${target} PARENT_SCOPE)
  endfunction()
  sens_baseline_plugin(model two_body)
  sens_baseline_plugin(model shuttle_reentry)
  set(sens_backend_src "${PROJECT_SOURCE_DIR}/backends")
  sens_baseline_plugin(backend dual ${sens_backend_src}/dual/src/dual.cpp)
  sens_baseline_plugin(backend hyperdual ${sens_backend_src}/hyperdual/src/hyperdual.cpp)
  # variational's rhs=directional is dual's and hyperdual's propagation (backends/CMakeLists.txt).
  sens_baseline_plugin(backend variational ${sens_backend_src}/variational/src/variational.cpp
                       ${sens_backend_src}/dual/src/dual.cpp ${sens_backend_src}/hyperdual/src/hyperdual.cpp)
  add_dependencies(test_backends ${sens_baseline_plugins})
  target_compile_definitions(test_backends PRIVATE SENS_TEST_BASELINE_PLUGIN_DIR="${sens_baseline_dir}")
endif()
