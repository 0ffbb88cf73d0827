find_package(GTest REQUIRED)
include(GoogleTest)

# sens_add_test(<name> SOURCES ... [LIBRARIES ...]): one GoogleTest executable, registered with CTest.
# Every test sees tests/support: the helpers shared by all test folders (sens_test/compare.hpp,
# sens_test/reference_orbit.hpp).
function(sens_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE sens_core sens_models sens_in_tree sens_test_support sens_flags GTest::gtest
                                         GTest::gtest_main ${ARG_LIBRARIES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE
    SENS_TEST_PLUGIN_DIR="${SENS_BUILD_PLUGIN_DIR}"
    SENS_TEST_BAD_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/bad_plugins"
    SENS_TEST_CLI="$<TARGET_FILE:sens_cli>"
    SENS_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "SENS_PLUGIN_PATH=")
endfunction()

# Formatting: every tracked C++ file as .clang-format says (needs clang-format and a git checkout).
find_program(SENS_CLANG_FORMAT NAMES clang-format-14 clang-format)
find_package(Git QUIET)
if(SENS_CLANG_FORMAT AND GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  add_test(NAME Repository.SourcesMatchClangFormat
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DCLANG_FORMAT=${SENS_CLANG_FORMAT}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
else()
  message(STATUS "sens: clang-format or a git checkout missing; the formatting test is not registered")
endif()

# The compiled helpers (sens_test/forwarding_dynamics.hpp), once for every test.
add_library(sens_test_support STATIC support/forwarding_dynamics.cpp)
target_include_directories(sens_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(sens_test_support PUBLIC sens_core PRIVATE sens_flags)

add_subdirectory(support)
add_subdirectory(core)
add_subdirectory(models)
if(SENS_HAVE_OCP)
  add_subdirectory(ocp)
endif()
add_subdirectory(physics)
add_subdirectory(backends)
add_subdirectory(engine)
add_subdirectory(parallel)
add_subdirectory(sdk)
add_subdirectory(docs)
