#include <sens/backends/cuda.hpp>
#include <sens/plugin/define.hpp>

SENS_DEFINE_BACKEND_PLUGIN(sens::backends::CudaBackend, "cuda",
                           "the seed's heterogeneous algorithm: state on the CPU, per-step STM/STT maps and their "
                           "reduction on the GPU (NVRTC)")
