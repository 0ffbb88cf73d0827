#include <sens/backends/finite_difference.hpp>
#include <sens/plugin/define.hpp>

SENS_DEFINE_BACKEND_PLUGIN(sens::backends::FiniteDifferenceBackend, "finite-difference",
                           "central differences CD3/CD5/CD7 of the whole propagation (frozen or adaptive mesh)")
