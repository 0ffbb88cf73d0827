# Cross-validation of every derivative backend on every model against `variational`, plus the
# finite-difference convergence orders, complex-step step independence, hyper-dual pairs = vector,
# control sensitivities and mesh identity.
sens_add_test(test_backends SOURCES test_backend_agreement.cpp test_backend_properties.cpp test_parameter_sensitivities.cpp test_output_times.cpp
                      test_wide_models.cpp test_methods.cpp test_cpu_dispatch.cpp test_compiled_state.cpp
              LIBRARIES sens_backend_impl_variational sens_backend_impl_dual sens_backend_impl_hyperdual
                        sens_backend_impl_finite_difference sens_backend_impl_complex_step)
