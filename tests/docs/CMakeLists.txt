# The documentation, tested: the paths the pages name exist, the quotes of files are verbatim, and
# the tutorials (docs/tutorials/) run as their pages say, with the results they report.

# Every path docs/architecture.md names exists; and those of the README and the other pages (not
# the CHANGELOG, which names files of the past).
add_test(NAME Docs.ArchitectureNamesOnlyExistingPaths
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPAGES=docs/architecture.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_paths.cmake)
add_test(NAME Docs.PagesNameOnlyExistingPaths
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPAGES=README.md,docs/**.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_paths.cmake)
# Every <!-- quote: FILE --> block in docs/ is what FILE says.
add_test(NAME Docs.QuotesAreVerbatim
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_quotes.cmake)
set_tests_properties(Docs.ArchitectureNamesOnlyExistingPaths Docs.PagesNameOnlyExistingPaths Docs.QuotesAreVerbatim
                     PROPERTIES LABELS docs)

# The your-own-model tutorial against an install, as tests/sdk does it (a scratch folder outside
# the build tree, named after it so that reruns hit the compiler cache): needs everything built.
string(MD5 sens_docs_hash "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${sens_docs_hash}" 0 10 sens_docs_hash)
set(sens_docs_tmp "/tmp")
if(DEFINED ENV{TMPDIR} AND IS_DIRECTORY "$ENV{TMPDIR}")
  set(sens_docs_tmp "$ENV{TMPDIR}")
endif()
set(sens_docs_flags "-Wall -Wextra -Wpedantic -Wshadow")
if(SENS_WERROR)
  string(APPEND sens_docs_flags " -Werror")
endif()
set(sens_docs_link_flags "")
if(SENS_SANITIZE)
  string(APPEND sens_docs_flags " -fsanitize=address,undefined -fno-omit-frame-pointer")
  set(sens_docs_link_flags "-fsanitize=address,undefined")
endif()
add_test(NAME Docs.TutorialYourOwnModel
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${CMAKE_BINARY_DIR}
                 -DWORK_DIR=${sens_docs_tmp}/sens-docs-test-${sens_docs_hash} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                 -DGENERATOR=${CMAKE_GENERATOR} -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -DCXX_FLAGS=${sens_docs_flags} -DLINKER_FLAGS=${sens_docs_link_flags}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_your_own_model.cmake)
set_tests_properties(Docs.TutorialYourOwnModel PROPERTIES
  LABELS "docs;sdk" ENVIRONMENT "SENS_PLUGIN_PATH=" TIMEOUT 900)

# The Python tutorials, with Debian's interpreter and the build tree's package, registered only when
# the package is built. The top-level CMakeLists.txt decides that (sens_find_python) after tests/ is
# read, so the registration is deferred to the end of the top-level directory.
function(sens_docs_python_tests)
  if(NOT SENS_HAVE_PYTHON OR NOT SENS_BUILD_TESTS)
    return()
  endif()
  set(env
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
    "PYTHONDONTWRITEBYTECODE=1"
    "SENS_PLUGIN_PATH="
    "SENS_TEST_CLI=$<TARGET_FILE:sens_cli>"
    "SENS_TEST_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "MPLBACKEND=Agg")
  foreach(t periodic_orbit monte_carlo)
    string(REPLACE "_" ";" words "${t}")
    set(name "")
    foreach(w IN LISTS words)
      string(SUBSTRING "${w}" 0 1 first)
      string(TOUPPER "${first}" first)
      string(SUBSTRING "${w}" 1 -1 rest)
      string(APPEND name "${first}${rest}")
    endforeach()
    add_test(NAME Docs.Tutorial${name}
             COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                     "${PROJECT_SOURCE_DIR}/tests/docs/test_${t}.py"
             WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
    set_tests_properties(Docs.Tutorial${name} PROPERTIES LABELS "docs;python" ENVIRONMENT "${env}")
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL sens_docs_python_tests)
