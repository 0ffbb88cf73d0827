# sens: the CMake functions that build sens plugins.
#
# Installed with the package (find_package(sens) includes this file) and used for the in-tree
# plugins too (plugins/CMakeLists.txt), so that both are built the one same way.
#
#   sens_add_model_plugin(<name> HEADER <file> TYPE <C++ type>
#                         [LIBRARIES <library>...] [OUTPUT_DIRECTORY <dir>]
#                         [DESTINATION <dir> | NO_INSTALL])
#
# builds `sens-model-<name>.so` from the model struct <TYPE> (fully qualified, e.g. `example::Drag`)
# that <file> declares (relative to the current source folder, or absolute). The function writes
# the plugin's source itself: the entry symbol (SENS_DEFINE_MODEL_PLUGIN) and the header's text,
# which the `cuda` backend compiles with NVRTC at run time (so the header may include nothing but
# sens/model.hpp). A <name> that is not the model's `name` is a compile-time error. An edit to the
# header reconfigures and rebuilds the plugin.
#
#   sens_add_backend_plugin(<name> NAMESPACE <namespace> HEADER <header>
#                           [SOURCES <file>...] [LIBRARIES <library>...] [OUTPUT_DIRECTORY <dir>]
#                           [DESTINATION <dir> | NO_INSTALL])
#
# builds `sens-backend-<name>.so` from a backend whose <namespace> (e.g. `my::backends::euler`)
# declares, in <header>, `inline constexpr const char* name` (= <name>), `description` and
# `std::unique_ptr<sens::SensitivityBackend> create()`; SOURCES and LIBRARIES implement it.
# <header> is a file (relative to the current source folder, or absolute) or, when no such file
# exists, an include name found on the include path (`sens/backends/variational.hpp`).
#
#   sens_embed_text(<file> <symbol> <out_var>)
#
# writes a source file defining `extern const char <symbol>[]`, the text of <file> (a model
# header, for ModelDynamics<M>(text, type) in a program of one's own that the `cuda` backend
# should run), and sets <out_var> to its path, to add to a target's sources.
#
# Both plugin functions make the target sens_model_<name> / sens_backend_<name> ('-' becomes '_'),
# linked to sens::core, which carries C++20 and -ffp-contract=off. The plugin is written to
# OUTPUT_DIRECTORY (default: SENS_PLUGIN_OUTPUT_DIRECTORY if set, else
# CMAKE_LIBRARY_OUTPUT_DIRECTORY if set, else the current binary folder) and installed into
# DESTINATION (default: <CMAKE_INSTALL_LIBDIR>/sens/plugins, i.e. where a sens installed into the
# same prefix looks without SENS_PLUGIN_PATH), unless NO_INSTALL. SENS_PLUGIN_LIBRARIES, if set, is
# linked into every plugin (the sens tree uses it for its warning flags). The generated sources are
# models/<name>.cpp and backends/<name>.cpp in the current binary folder.
include_guard(GLOBAL)

# The arguments both functions share, checked; sets _sens_out, _sens_dest (empty: no install).
macro(_sens_plugin_common kind name)
  string(LENGTH "${name}" _sens_name_length)
  if(NOT "${name}" MATCHES "^[A-Za-z0-9_-]+$" OR _sens_name_length GREATER 64)
    message(FATAL_ERROR "sens_add_${kind}_plugin: '${name}' is not a plugin name (letters, digits, '_' and '-', "
                        "at most 64)")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "sens_add_${kind}_plugin(${name}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(ARG_DESTINATION AND ARG_NO_INSTALL)
    message(FATAL_ERROR "sens_add_${kind}_plugin(${name}): DESTINATION and NO_INSTALL exclude each other")
  endif()
  if(NOT ARG_HEADER)
    message(FATAL_ERROR "sens_add_${kind}_plugin(${name}): HEADER <file> is required")
  endif()
  if(ARG_OUTPUT_DIRECTORY)
    set(_sens_out "${ARG_OUTPUT_DIRECTORY}")
  elseif(SENS_PLUGIN_OUTPUT_DIRECTORY)
    set(_sens_out "${SENS_PLUGIN_OUTPUT_DIRECTORY}")
  elseif(CMAKE_LIBRARY_OUTPUT_DIRECTORY)
    set(_sens_out "${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
  else()
    set(_sens_out "${CMAKE_CURRENT_BINARY_DIR}")
  endif()
  set(_sens_dest "")
  if(ARG_DESTINATION)
    set(_sens_dest "${ARG_DESTINATION}")
  elseif(NOT ARG_NO_INSTALL)
    if(CMAKE_INSTALL_LIBDIR)
      set(_sens_dest "${CMAKE_INSTALL_LIBDIR}/sens/plugins")
    else()
      set(_sens_dest "lib/sens/plugins")
    endif()
  endif()
endmacro()

# Writes `content` to `file` only when it differs, so that an unchanged plugin is not rebuilt.
function(_sens_write_if_changed file content)
  file(WRITE "${file}.tmp" "${content}")
  configure_file("${file}.tmp" "${file}" COPYONLY)
  file(REMOVE "${file}.tmp")
endfunction()

# Reads `file` into `out_var` for a raw string literal R"sens_embed(...)sens_embed"; an edit to
# the file reconfigures.
function(_sens_read_embeddable file out_var)
  file(READ "${file}" text)
  string(FIND "${text}" ")sens_embed\"" collides)
  if(NOT collides EQUAL -1)
    message(FATAL_ERROR "sens: ${file} contains ')sens_embed\"', the delimiter its text is embedded with")
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${file}")
  set(${out_var} "${text}" PARENT_SCOPE)
endfunction()

function(sens_embed_text file symbol out_var)
  if(NOT "${symbol}" MATCHES "^[A-Za-z_][A-Za-z0-9_]*$")
    message(FATAL_ERROR "sens_embed_text: '${symbol}' is not a C++ identifier")
  endif()
  get_filename_component(file "${file}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  _sens_read_embeddable("${file}" text)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/embedded_${symbol}.cpp")
  _sens_write_if_changed("${out}" "// Generated by sens_embed_text from ${file}; do not edit.
extern const char ${symbol}[];
const char ${symbol}[] = R\"sens_embed(${text})sens_embed\";
")
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()

# The loadable module itself, from the generated shim and `sources`.
function(_sens_plugin_target kind name shim out dest)
  string(REPLACE "-" "_" target "sens_${kind}_${name}")
  add_library(${target} MODULE "${shim}" ${ARGN})
  target_link_libraries(${target} PRIVATE sens::core ${SENS_PLUGIN_LIBRARIES} ${ARG_LIBRARIES})
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    SUFFIX ".so"
    OUTPUT_NAME "sens-${kind}-${name}"
    LIBRARY_OUTPUT_DIRECTORY "${out}"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  # The entry symbol is the plugin's only export: the sens templates it instantiates, its own and
  # those of the static libraries it links, bind inside it and neither interpose nor are interposed
  # by the host's or another plugin's copies.
  target_link_options(${target} PRIVATE "LINKER:--exclude-libs,ALL")
  if(dest)
    # Installed, the plugin finds the libsens of its prefix relative to itself (a moved prefix
    # still works); the link path is the fallback for a plugin installed elsewhere than sens.
    set(libdir lib)
    if(CMAKE_INSTALL_LIBDIR)
      set(libdir "${CMAKE_INSTALL_LIBDIR}")
    endif()
    file(RELATIVE_PATH up "/sens_prefix/${dest}" "/sens_prefix/${libdir}")  # ../.. for lib/sens/plugins
    string(REGEX REPLACE "/$" "" up "${up}")
    if(up)
      set(up "/${up}")
    endif()
    set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN${up}" INSTALL_RPATH_USE_LINK_PATH ON)
    install(TARGETS ${target} LIBRARY DESTINATION "${dest}")
  endif()
  set_property(GLOBAL APPEND PROPERTY SENS_PLUGIN_TARGETS ${target})
endfunction()

function(sens_add_model_plugin name)
  cmake_parse_arguments(ARG "NO_INSTALL" "HEADER;TYPE;OUTPUT_DIRECTORY;DESTINATION" "LIBRARIES" ${ARGN})
  _sens_plugin_common(model "${name}")
  if(NOT ARG_TYPE)
    message(FATAL_ERROR "sens_add_model_plugin(${name}): TYPE <the model struct's fully qualified C++ type> is "
                        "required")
  endif()
  get_filename_component(header "${ARG_HEADER}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  if(NOT EXISTS "${header}" OR IS_DIRECTORY "${header}")
    message(FATAL_ERROR "sens_add_model_plugin(${name}): HEADER '${ARG_HEADER}' is not a file (looked for ${header})")
  endif()
  if(header MATCHES "[\"\n]" OR header MATCHES "\\\\")
    message(FATAL_ERROR "sens_add_model_plugin(${name}): the header's path '${header}' has a quote, backslash or "
                        "newline, which cannot be #included")
  endif()
  _sens_read_embeddable("${header}" text)
  set(shim "${CMAKE_CURRENT_BINARY_DIR}/models/${name}.cpp")
  _sens_write_if_changed("${shim}" "\
// The plugin sens-model-${name}.so, written by sens_add_model_plugin(${name}) from
// ${header}; do not edit.
#include \"${header}\"

#include <sens/plugin/define.hpp>
#include <string_view>

namespace {
// The model header's text: the `cuda` backend compiles it with NVRTC at run time.
constexpr char sens_model_source[] = R\"sens_embed(${text})sens_embed\";
static_assert(std::string_view(${ARG_TYPE}::name) == \"${name}\",
              \"sens_add_model_plugin(${name} ... TYPE ${ARG_TYPE}): the plugin's name must be the model's `name`\");
}  // namespace

SENS_DEFINE_MODEL_PLUGIN(${ARG_TYPE}, sens_model_source, \"${ARG_TYPE}\")
")
  _sens_plugin_target(model "${name}" "${shim}" "${_sens_out}" "${_sens_dest}")
endfunction()

function(sens_add_backend_plugin name)
  cmake_parse_arguments(ARG "NO_INSTALL" "HEADER;NAMESPACE;OUTPUT_DIRECTORY;DESTINATION" "SOURCES;LIBRARIES" ${ARGN})
  _sens_plugin_common(backend "${name}")
  if(NOT ARG_NAMESPACE)
    message(FATAL_ERROR "sens_add_backend_plugin(${name}): NAMESPACE <the namespace with name, description and "
                        "create()> is required")
  endif()
  get_filename_component(header "${ARG_HEADER}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  if(EXISTS "${header}" AND NOT IS_DIRECTORY "${header}")
    set(include "\"${header}\"")
  else()
    set(include "<${ARG_HEADER}>")
  endif()
  set(shim "${CMAKE_CURRENT_BINARY_DIR}/backends/${name}.cpp")
  _sens_write_if_changed("${shim}" "\
// The plugin sens-backend-${name}.so, written by sens_add_backend_plugin(${name}); do not edit.
#include ${include}

#include <sens/plugin/define.hpp>
#include <string_view>

static_assert(std::string_view(${ARG_NAMESPACE}::name) == \"${name}\",
              \"sens_add_backend_plugin(${name} ... NAMESPACE ${ARG_NAMESPACE}): the plugin's name must be the \"
              \"backend's `name`\");

SENS_DEFINE_BACKEND_PLUGIN(${ARG_NAMESPACE})
")
  _sens_plugin_target(backend "${name}" "${shim}" "${_sens_out}" "${_sens_dest}" ${ARG_SOURCES})
endfunction()
