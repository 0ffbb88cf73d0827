// A bad plugin: an entry of the next (hypothetical) ABI version whose layout after the first field
// is unknown to this host; here the symbol is nothing but that first field. The host may read the
// version and nothing else (under AddressSanitizer, reading further is a global-buffer-overflow).
#include <sens/plugin/abi.h>
#include <stdint.h>

struct short_entry {
  uint32_t abi_version;
};

extern "C" SENS_PLUGIN_EXPORT const short_entry sens_plugin_entry = {SENS_ABI_VERSION + 1};
