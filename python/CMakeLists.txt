# The Python package `import sens` (docs/python.md): the compiled part sens._sens (pybind11) and
# the pure-Python package around it, assembled in ${CMAKE_BINARY_DIR}/python (importable with
# PYTHONPATH=build/python) and installed into the prefix's site-packages.
#
# Found by sens_find_python() in the top-level CMakeLists.txt: SENS_HAVE_PYTHON, Python3_*, and
# the pybind11 package.

set(SENS_PYTHON_BUILD_DIR "${CMAKE_BINARY_DIR}/python")

pybind11_add_module(sens_python MODULE NO_EXTRAS
  src/module.cpp
  src/arrays.cpp
  src/errors.cpp
  src/plugins.cpp
  src/propagation.cpp
  src/uncertainty.cpp
  src/validation.cpp)
target_link_libraries(sens_python PRIVATE sens_core sens_flags)
if(SENS_HAVE_OCP)
  target_sources(sens_python PRIVATE src/ocp.cpp)
  target_link_libraries(sens_python PRIVATE sens_ocp)
  target_compile_definitions(sens_python PRIVATE SENS_PYTHON_WITH_OCP=1)
endif()
target_include_directories(sens_python PRIVATE src)
# Where sens.build_model looks for the SDK (find_package(sens)) besides $SENS_SDK_PREFIX.
set_source_files_properties(src/module.cpp PROPERTIES COMPILE_DEFINITIONS
  "SENS_PYTHON_INSTALL_PREFIX=\"${CMAKE_INSTALL_PREFIX}\";SENS_PYTHON_BUILD_DIR=\"${CMAKE_BINARY_DIR}\";SENS_PYTHON_SITE_DIR=\"${SENS_PYTHON_INSTALL_DIR}\"")
target_include_directories(sens_python SYSTEM PRIVATE ${Python3_NumPy_INCLUDE_DIRS})
# The installed module finds libsens relative to itself, so the prefix can move.
file(RELATIVE_PATH sens_python_to_lib "${CMAKE_INSTALL_PREFIX}/${SENS_PYTHON_INSTALL_DIR}/sens"
     "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(sens_python PROPERTIES
  OUTPUT_NAME _sens
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY "${SENS_PYTHON_BUILD_DIR}/sens"
  BUILD_RPATH "${CMAKE_BINARY_DIR}/lib"
  INSTALL_RPATH "$ORIGIN/${sens_python_to_lib}")

# The pure-Python files, copied next to the compiled module at build time.
set(sens_python_sources
  sens/__init__.py
  sens/__init__.pyi
  sens/build.py
  sens/_checks.py
  sens/_results.py
  sens/distributed.py
  sens/distributed.pyi
  sens/ocp.py
  sens/ocp.pyi
  sens/py.typed)
set(sens_python_copies "")
foreach(f IN LISTS sens_python_sources)
  add_custom_command(OUTPUT "${SENS_PYTHON_BUILD_DIR}/${f}"
    COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/${f}" "${SENS_PYTHON_BUILD_DIR}/${f}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${f}"
    COMMENT "sens python: ${f}")
  list(APPEND sens_python_copies "${SENS_PYTHON_BUILD_DIR}/${f}")
endforeach()
add_custom_target(sens_python_files ALL DEPENDS ${sens_python_copies})
add_dependencies(sens_python sens_python_files)

install(TARGETS sens_python LIBRARY DESTINATION "${SENS_PYTHON_INSTALL_DIR}/sens")
foreach(f IN LISTS sens_python_sources)
  install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/${f}" DESTINATION "${SENS_PYTHON_INSTALL_DIR}/sens")
endforeach()

# The tests: pytest through ctest, one entry per file so that ctest -j spreads them.
if(SENS_BUILD_TESTS)
  set(sens_python_test_env
    "PYTHONPATH=${SENS_PYTHON_BUILD_DIR}"
    "PYTHONDONTWRITEBYTECODE=1"
    "SENS_PLUGIN_PATH="
    "SENS_TEST_CLI=$<TARGET_FILE:sens_cli>"
    "SENS_TEST_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    "SENS_TEST_HAVE_OCP=${SENS_HAVE_OCP}"
    "SENS_TEST_BUILD_DIR=${CMAKE_BINARY_DIR}"
    "MPLBACKEND=Agg")
  foreach(t api cli_equality batch errors validate uncertainty distributed examples ocp build_model)
    add_test(NAME python.${t}
      COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
              "${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${t}.py"
      WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
    set_tests_properties(python.${t} PROPERTIES LABELS "python" ENVIRONMENT "${sens_python_test_env}")
  endforeach()
  set_tests_properties(python.distributed PROPERTIES LABELS "python;distributed" TIMEOUT 600)
  # installs the build tree into a temporary prefix: needs everything built (the README's command)
  set_tests_properties(python.build_model PROPERTIES LABELS "python;sdk" TIMEOUT 900)
endif()
