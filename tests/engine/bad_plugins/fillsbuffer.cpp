// A bad plugin: create() fails and fills the whole error buffer without a terminating NUL. The
// host must not print past it (stack bytes).
#include <sens/plugin/abi.h>
#include <string.h>

namespace {
void* create(char* error, size_t error_size) {
  if (error && error_size) memset(error, 'A', error_size);
  return nullptr;
}
void destroy(void* /*object*/) {}
}  // namespace

extern "C" SENS_PLUGIN_EXPORT const sens_plugin_entry_v sens_plugin_entry = {
    SENS_ABI_VERSION, SENS_PLUGIN_MODEL, "fillsbuffer", "create() fills the error buffer", "test", &create, &destroy};
