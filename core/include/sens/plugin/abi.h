/* sens plugin ABI: the one symbol a plugin exports.
 *
 * A plugin is a shared library that exports exactly one C symbol, `sens_plugin_entry`, of type
 * `const sens_plugin_entry_v`. Its FIRST field is the ABI version; a host reads it before
 * anything else and refuses a plugin of another version (the layout of the rest may differ).
 *
 * Lifetime: `create` returns a new object (a sens::Dynamics* for a model, a
 * sens::SensitivityBackend* for a backend) that must be passed back to the same plugin's
 * `destroy`; the host keeps the library loaded as long as any such object lives (see
 * sens/plugin/registry.hpp). `create` never throws: on failure it returns NULL and writes a
 * message of at most error_size bytes (NUL included) into `error`.
 * Threads: `create` and `destroy` may be called from any thread, never concurrently on the same
 * object. */
#ifndef SENS_PLUGIN_ABI_H
#define SENS_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#include <sens/config.hpp>

#ifdef __cplusplus
extern "C" {
#endif

#define SENS_PLUGIN_ENTRY_SYMBOL "sens_plugin_entry"

enum sens_plugin_kind { SENS_PLUGIN_MODEL = 1, SENS_PLUGIN_BACKEND = 2 };

typedef struct sens_plugin_entry_v {
  uint32_t abi_version;    /* SENS_ABI_VERSION of the headers the plugin was built with */
  uint32_t kind;           /* enum sens_plugin_kind */
  const char* name;        /* e.g. "two_body", "variational" */
  const char* description; /* one line */
  const char* build_info;  /* compiler and sens version, for `sens list` */
  void* (*create)(char* error, size_t error_size);
  void (*destroy)(void* object);
} sens_plugin_entry_v;

#ifdef __cplusplus
}
#endif

#if defined(__GNUC__)
#define SENS_PLUGIN_EXPORT __attribute__((visibility("default")))
#else
#define SENS_PLUGIN_EXPORT
#endif

#endif /* SENS_PLUGIN_ABI_H */
