find_package(GTest REQUIRED)
include(GoogleTest)

# sens_add_test(<name> SOURCES ... [LIBRARIES ...]): one GoogleTest executable, registered with CTest.
# Every test sees tests/support: the helpers shared by all test folders (sens_test/compare.hpp,
# sens_test/reference_orbit.hpp).
function(sens_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE sens_core sens_models sens_flags GTest::gtest GTest::gtest_main ${ARG_LIBRARIES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE
    SENS_TEST_PLUGIN_DIR="${SENS_BUILD_PLUGIN_DIR}"
    SENS_TEST_BAD_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/bad_plugins"
    SENS_TEST_CLI="$<TARGET_FILE:sens_cli>"
    SENS_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "SENS_PLUGIN_PATH=")
endfunction()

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
