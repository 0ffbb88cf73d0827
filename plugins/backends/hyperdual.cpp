#include <sens/backends/hyperdual.hpp>
#include <sens/plugin/define.hpp>

SENS_DEFINE_BACKEND_PLUGIN(sens::backends::HyperDualBackend, "hyperdual",
                           "hyper-dual numbers through the whole propagation (exact STM + STT; mode=vector|pairs)")
