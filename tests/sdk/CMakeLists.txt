# The installed SDK, tested from an install as a user outside the tree uses it: the
# package (find_package(sens), the plugin functions, the headers), the examples built against it,
# the installed `sens` and a moved prefix. check_sdk.cmake says what it does; about 40 s on two
# cores from a cold compiler cache (the drag model's plugin is most of it).
#
# The scratch folder is outside the build tree, named after it so that reruns hit the compiler
# cache (the paths in the commands are the same).
string(MD5 sens_sdk_hash "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${sens_sdk_hash}" 0 10 sens_sdk_hash)
set(sens_sdk_tmp "/tmp")
if(DEFINED ENV{TMPDIR} AND IS_DIRECTORY "$ENV{TMPDIR}")
  set(sens_sdk_tmp "$ENV{TMPDIR}")
endif()
# The examples are compiled with the tree's warnings (they must build clean for users too).
set(sens_sdk_flags "-Wall -Wextra -Wpedantic -Wshadow")
if(SENS_WERROR)
  string(APPEND sens_sdk_flags " -Werror")
endif()
set(sens_sdk_link_flags "")
if(SENS_SANITIZE)  # an instrumented libsens needs instrumented programs
  string(APPEND sens_sdk_flags " -fsanitize=address,undefined -fno-omit-frame-pointer")
  set(sens_sdk_link_flags "-fsanitize=address,undefined")
endif()
add_test(NAME Sdk.InstalledPackageBuildsAndRunsTheExamples
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${CMAKE_BINARY_DIR}
                 -DWORK_DIR=${sens_sdk_tmp}/sens-sdk-test-${sens_sdk_hash} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                 -DGENERATOR=${CMAKE_GENERATOR} -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -DCXX_FLAGS=${sens_sdk_flags} -DLINKER_FLAGS=${sens_sdk_link_flags} -DHAVE_CUDA=${SENS_HAVE_CUDA}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_sdk.cmake)
set_tests_properties(Sdk.InstalledPackageBuildsAndRunsTheExamples PROPERTIES
  LABELS sdk ENVIRONMENT "SENS_PLUGIN_PATH=" TIMEOUT 900)

# The README's "Using sens from C++" quotes examples/stm_program/main.cpp (which the test above
# builds and runs) verbatim.
add_test(NAME Sdk.ReadmeQuotesTheStmProgram
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_quote.cmake)

# The example model's kernels for the `cuda` backend, compiled by NVRTC without a device.
if(SENS_HAVE_CUDA)
  sens_embed_text("${PROJECT_SOURCE_DIR}/examples/drag_model/drag.hpp" sens_sdk_drag_source sens_sdk_drag_text)
  sens_add_test(test_example_model_nvrtc SOURCES test_example_model_nvrtc.cpp ${sens_sdk_drag_text}
                LIBRARIES sens_backend_impl_cuda)
  target_include_directories(test_example_model_nvrtc PRIVATE ${PROJECT_SOURCE_DIR}/examples/drag_model)
endif()
