# The scalar types: the rules they share as typed tests (test_scalar_rules.cpp), what is particular
# to each in its own file, and the bit-for-bit agreement of their first-order parts.
sens_add_test(test_scalars SOURCES test_scalar_rules.cpp test_dual.cpp test_hyper_dual.cpp test_hyper_pair.cpp
                                   test_scalar_agreement.cpp)
sens_add_test(test_integrator SOURCES test_erk.cpp test_compose.cpp test_integrator_methods.cpp)
