# Every in-tree model and backend as a loadable plugin (sens-<kind>-<name>.so), built with the
# installed package's own functions (cmake/SensPlugins.cmake), which write each plugin's source
# themselves: there is no hand-written shim to rot, and what users get is what the tree uses.
set(SENS_PLUGIN_OUTPUT_DIRECTORY "${SENS_BUILD_PLUGIN_DIR}")
set(SENS_PLUGIN_LIBRARIES sens_flags)  # the tree's warnings (-Werror in CI) on the generated sources

set(sens_model_headers "${PROJECT_SOURCE_DIR}/models/include/sens/models")
sens_add_model_plugin(two_body HEADER ${sens_model_headers}/two_body.hpp TYPE sens::models::TwoBody)
sens_add_model_plugin(two_body_j2 HEADER ${sens_model_headers}/two_body_j2.hpp TYPE sens::models::TwoBodyJ2)
sens_add_model_plugin(cr3bp HEADER ${sens_model_headers}/cr3bp.hpp TYPE sens::models::Cr3bp)
sens_add_model_plugin(orbit_raising HEADER ${sens_model_headers}/orbit_raising.hpp TYPE sens::models::OrbitRaising)
sens_add_model_plugin(shuttle_reentry HEADER ${sens_model_headers}/shuttle_reentry.hpp
                      TYPE sens::models::ShuttleReentry)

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
