// A bad plugin: its name holds a newline and a terminal escape sequence (it would rewrite the
// screen when printed). The host must refuse it, showing the bytes escaped.
#include <sens/plugin/abi.h>

namespace {
void* create(char* /*error*/, size_t /*error_size*/) { return nullptr; }
void destroy(void* /*object*/) {}
}  // namespace

extern "C" SENS_PLUGIN_EXPORT const sens_plugin_entry_v sens_plugin_entry = {
    SENS_ABI_VERSION, SENS_PLUGIN_MODEL, "bad\nname\x1b[2J", "a name with control characters", "test",
    &create,          &destroy};
