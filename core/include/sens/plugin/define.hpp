// sens: macros that turn a model or a backend into a plugin (used by the shims in plugins/).
//
//   SENS_DEFINE_MODEL_PLUGIN(sens::models::TwoBody, two_body_source, "sens::models::TwoBody")
//   SENS_DEFINE_BACKEND_PLUGIN(sens::backends::variational)
//
// Each defines the single exported entry symbol. The entry's name and description are the
// model's (M::name, M::description) or the backend's (its namespace's `name` and `description`,
// which its BackendInfo uses too): one source each. Exceptions are caught inside the plugin and
// reported through the error buffer; they never cross the C boundary.
#pragma once

#include <sens/plugin/abi.h>

#include <cstdio>
#include <exception>
#include <new>
#include <sens/backend.hpp>
#include <sens/dynamics.hpp>
#include <sens/model_adapter.hpp>

#define SENS_BUILD_INFO "sens " SENS_VERSION_STRING ", " __VERSION__

namespace sens::detail {
template <class Make>
void* guarded_create(Make&& make, char* error, std::size_t error_size) noexcept {
  try {
    return make();
  } catch (const std::exception& e) {
    if (error && error_size) std::snprintf(error, error_size, "%s", e.what());
  } catch (...) {
    if (error && error_size) std::snprintf(error, error_size, "unknown exception");
  }
  return nullptr;
}
}  // namespace sens::detail

#define SENS_DEFINE_MODEL_PLUGIN(ModelType, source_text, type_name)                                                  \
  namespace {                                                                                                        \
  void* sens_plugin_create(char* error, size_t error_size) {                                                         \
    return ::sens::detail::guarded_create(                                                                           \
        [] { return static_cast<::sens::Dynamics*>(new ::sens::ModelDynamics<ModelType>(source_text, type_name)); }, \
        error, error_size);                                                                                          \
  }                                                                                                                  \
  void sens_plugin_destroy(void* object) { delete static_cast<::sens::Dynamics*>(object); }                          \
  }                                                                                                                  \
  extern "C" SENS_PLUGIN_EXPORT const sens_plugin_entry_v                                                            \
      sens_plugin_entry = {SENS_ABI_VERSION,    SENS_PLUGIN_MODEL,                                                   \
                           ModelType::name,     ::sens::detail::ModelTraits<ModelType>::description(),               \
                           SENS_BUILD_INFO,     &sens_plugin_create,                                                 \
                           &sens_plugin_destroy};

#define SENS_DEFINE_BACKEND_PLUGIN(backend_namespace)                                                          \
  namespace {                                                                                                  \
  void* sens_plugin_create(char* error, size_t error_size) {                                                   \
    return ::sens::detail::guarded_create(                                                                     \
        [] { return static_cast<::sens::SensitivityBackend*>(backend_namespace::create().release()); }, error, \
        error_size);                                                                                           \
  }                                                                                                            \
  void sens_plugin_destroy(void* object) { delete static_cast<::sens::SensitivityBackend*>(object); }          \
  }                                                                                                            \
  extern "C" SENS_PLUGIN_EXPORT const sens_plugin_entry_v sens_plugin_entry = {                                \
      SENS_ABI_VERSION, SENS_PLUGIN_BACKEND, backend_namespace::name, backend_namespace::description,          \
      SENS_BUILD_INFO,  &sens_plugin_create, &sens_plugin_destroy};
