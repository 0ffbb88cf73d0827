#include <sens/backends/parallel.hpp>
#include <sens/plugin/define.hpp>

SENS_DEFINE_BACKEND_PLUGIN(sens::backends::ParallelBackend, "parallel",
                           "the seed's per-step algorithm on CPU threads (state on one thread, per-step STM/STT maps "
                           "and their reduction on the others)")
