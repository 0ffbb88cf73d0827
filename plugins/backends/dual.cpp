#include <sens/backends/dual.hpp>
#include <sens/plugin/define.hpp>

SENS_DEFINE_BACKEND_PLUGIN(sens::backends::DualBackend, "dual",
                           "forward-mode dual numbers through the whole propagation (exact STM and dxf/du)")
