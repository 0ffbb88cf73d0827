# The engine seen from outside: plugin loading and its error paths, the engine's validation and
# integration failures, orbital elements, the `sens` command line end to end, and the README's
# "write a model" example.

# Deliberately broken plugins, one defect each, built next to the tests (never into the real
# plugin folder, so `sens list` does not see them). SENS_TEST_BAD_PLUGIN_DIR (tests/CMakeLists.txt)
# is ${CMAKE_CURRENT_BINARY_DIR}/bad_plugins of the directory that calls sens_add_test, i.e. this
# one.
set(SENS_ENGINE_BAD_PLUGIN_DIR "${CMAKE_CURRENT_BINARY_DIR}/bad_plugins")
set(sens_engine_bad_plugins)
# `decay` and `escapes` are the exceptions: valid models, one with a generic state for the
# command-line tests, one with control characters in its texts. `fillsbuffer` fills create()'s
# error buffer without a NUL, `badname` has a name with control characters.
foreach(bad abi999 abi_next_short noentry createfails badkind incomplete decay escapes fillsbuffer badname)
  set(target sens_test_bad_plugin_${bad})
  add_library(${target} MODULE bad_plugins/${bad}.cpp)
  if(bad STREQUAL "decay" OR bad STREQUAL "escapes")
    target_link_libraries(${target} PRIVATE sens_core sens_flags)
    set_target_properties(${target} PROPERTIES BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
    # No STB_GNU_UNIQUE symbols (they would pin the library in memory), so a test can see it
    # unloaded once the last object it made is gone.
    target_compile_options(${target} PRIVATE -fno-gnu-unique)
  else()
    # Only the C entry struct: no link to sens_core, as a foreign plugin would be.
    target_link_libraries(${target} PRIVATE sens_flags)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/core/include ${SENS_GENERATED_INCLUDE_DIR})
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "sens-model-${bad}"
    LIBRARY_OUTPUT_DIRECTORY "${SENS_ENGINE_BAD_PLUGIN_DIR}")
  list(APPEND sens_engine_bad_plugins ${target})
endforeach()

# Test plugins built against libsens (C++ objects): sens-<kind>-<name>.so from <source>.
function(sens_add_test_plugin kind name source)
  cmake_parse_arguments(ARG "" "" "LIBRARIES;DEFINITIONS" ${ARGN})
  set(target sens_test_bad_plugin_${name})
  add_library(${target} MODULE ${source})
  target_link_libraries(${target} PRIVATE sens_core sens_flags ${ARG_LIBRARIES})
  target_compile_definitions(${target} PRIVATE ${ARG_DEFINITIONS})
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME "sens-${kind}-${name}"
    LIBRARY_OUTPUT_DIRECTORY "${SENS_ENGINE_BAD_PLUGIN_DIR}"
    BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
  set(sens_engine_bad_plugins ${sens_engine_bad_plugins} ${target} PARENT_SCOPE)
endfunction()

# A backend that is wrong on purpose (claims to be exact, perturbs the STM), for validate's
# mismatch path; `defective`, variational with one defect chosen by its option `defect`.
sens_add_test_plugin(backend skewed bad_plugins/skewed.cpp LIBRARIES sens_backend_impl_variational)
sens_add_test_plugin(backend defective bad_plugins/defective.cpp LIBRARIES sens_backend_impl_variational)
# Models whose Dynamics reports a state dimension of 0 or -1.
sens_add_test_plugin(model nostate bad_plugins/baddims.cpp DEFINITIONS SENS_TEST_MODEL_NAME="nostate" SENS_TEST_STATE_DIM=0)
sens_add_test_plugin(model negstate bad_plugins/baddims.cpp DEFINITIONS SENS_TEST_MODEL_NAME="negstate" SENS_TEST_STATE_DIM=-1)

get_property(sens_engine_plugin_targets GLOBAL PROPERTY SENS_PLUGIN_TARGETS)

sens_add_test(test_engine_plugins SOURCES test_plugins.cpp test_plugin_trust.cpp)
sens_add_test(test_engine_validation SOURCES test_validation.cpp test_backend_validation.cpp
              LIBRARIES sens_backend_impl_variational sens_backend_impl_dual sens_backend_impl_hyperdual
              sens_backend_impl_finite_difference sens_backend_impl_complex_step)
sens_add_test(test_engine_elements SOURCES test_elements.cpp)
sens_add_test(test_engine_cli SOURCES test_cli.cpp test_cli_output.cpp test_cli_run.cpp test_cli_plugins.cpp
              LIBRARIES sens_backend_impl_variational nlohmann_json::nlohmann_json sens_cli_commands)
sens_add_test(test_readme_example SOURCES test_readme_example.cpp LIBRARIES sens_backend_impl_variational)
sens_add_test(test_engine_batch SOURCES test_batch.cpp
              LIBRARIES sens_backend_impl_dual sens_backend_impl_hyperdual)
sens_add_test(test_engine_cli_batch SOURCES test_cli_batch.cpp test_cli_uncertainty.cpp
              LIBRARIES nlohmann_json::nlohmann_json)
sens_add_test(test_engine_uncertainty SOURCES test_uncertainty.cpp
              LIBRARIES sens_backend_impl_hyperdual sens_backend_impl_variational)

# Every test here may load the built plugins or run the built `sens`.
foreach(t test_engine_plugins test_engine_validation test_engine_elements test_engine_cli test_readme_example
         test_engine_batch test_engine_cli_batch test_engine_uncertainty)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(${t} sens_cli ${sens_engine_plugin_targets} ${sens_engine_bad_plugins})
endforeach()

# The README quotes the example model verbatim.
add_test(NAME ReadmeExample.ReadmeQuotesTheTestedModel
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_example.cmake)

# The issue's full concurrency count, 8 writers x 300 rounds (about a minute on two cores): a
# separate test labelled slow (`ctest -L slow`; `ctest -LE slow` leaves it out).
add_test(NAME CliOutputSlow.EightConcurrentWriters300Rounds
         COMMAND test_engine_cli --gtest_filter=CliOutput.EightConcurrentWritersOfOnePath)
set_tests_properties(CliOutputSlow.EightConcurrentWriters300Rounds PROPERTIES
  LABELS slow ENVIRONMENT "SENS_PLUGIN_PATH=;SENS_TEST_CONCURRENT_ROUNDS=300" TIMEOUT 1200)

# The README's first command builds only the tool and the plugins (target sens_tools, apps/).
add_test(NAME Repository.ToolsTargetBuildsOnlyTheToolAndPlugins
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${CMAKE_BINARY_DIR}
                 -DGENERATOR=${CMAKE_GENERATOR} -DNINJA=${CMAKE_MAKE_PROGRAM}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tools_target.cmake)
