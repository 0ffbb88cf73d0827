# sens_find_python(): decides whether the Python package (python/) is built.
#
# The interpreter is Debian's /usr/bin/python3 unless Python3_EXECUTABLE is given: a pyenv or
# virtualenv python first on PATH lacks Debian's numpy and pybind11. Needs the interpreter, its
# headers (python3-dev), numpy (python3-numpy) and pybind11's CMake package (pybind11-dev).
# Sets SENS_HAVE_PYTHON and the cache variable SENS_PYTHON_INSTALL_DIR (site-packages relative to
# the install prefix), and says in the configure output why the package is left out. A macro, not
# a function: FindPython3 and pybind11 leave variables that pybind11_add_module needs in the
# caller's scope.
macro(sens_find_python)
  set(SENS_HAVE_PYTHON OFF)
  set(sens_python_why "")
  string(TOUPPER "${SENS_WITH_PYTHON}" sens_python_mode)
  if(sens_python_mode STREQUAL "OFF")
    set(sens_python_why "SENS_WITH_PYTHON=OFF")
  elseif(NOT sens_python_mode MATCHES "^(ON|AUTO)$")
    message(FATAL_ERROR "SENS_WITH_PYTHON must be AUTO, ON or OFF, but '${SENS_WITH_PYTHON}' was given")
  else()
    if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
      set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the sens package is built for")
    endif()
    find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
    if(NOT Python3_Interpreter_FOUND)
      set(sens_python_why "no Python 3 interpreter (Debian: python3)")
    elseif(NOT Python3_Development.Module_FOUND)
      set(sens_python_why "the Python headers of ${Python3_EXECUTABLE} were not found (Debian: python3-dev)")
    elseif(NOT Python3_NumPy_FOUND)
      set(sens_python_why "numpy is not importable by ${Python3_EXECUTABLE} (Debian: python3-numpy)")
    else()
      find_package(pybind11 2.6 CONFIG QUIET)
      if(NOT pybind11_FOUND)
        set(sens_python_why "pybind11's CMake package was not found (Debian: pybind11-dev)")
      endif()
    endif()
  endif()
  if(sens_python_why)
    if(sens_python_mode STREQUAL "ON")
      message(FATAL_ERROR "sens: SENS_WITH_PYTHON=ON but ${sens_python_why}")
    endif()
    message(STATUS "sens: Python package not built: ${sens_python_why}")
  else()
    # site-packages relative to the prefix: Debian's interpreter reads <prefix>/lib/python3.X/
    # dist-packages for the prefix /usr/local (its posix_local scheme), so strip whichever prefix
    # the interpreter's own site-packages starts with.
    execute_process(
      COMMAND "${Python3_EXECUTABLE}" -c
              "import sys, sysconfig, os; p = sysconfig.get_path('platlib'); b = [q for q in (os.path.join(sys.prefix, 'local'), sys.prefix) if p.startswith(q + os.sep)]; print(os.path.relpath(p, b[0]) if b else 'lib/python%d.%d/site-packages' % sys.version_info[:2])"
      OUTPUT_VARIABLE sens_python_site RESULT_VARIABLE sens_python_rc OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT sens_python_rc EQUAL 0 OR sens_python_site STREQUAL "")
      set(sens_python_site "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
    endif()
    set(SENS_PYTHON_INSTALL_DIR "${sens_python_site}" CACHE STRING
        "Where `cmake --install` puts the sens Python package, relative to the prefix")
    message(STATUS "sens: Python package ON (${Python3_EXECUTABLE} ${Python3_VERSION}, numpy ${Python3_NumPy_VERSION}, "
                   "pybind11 ${pybind11_VERSION}; installs into <prefix>/${SENS_PYTHON_INSTALL_DIR})")
    set(SENS_HAVE_PYTHON ON)
  endif()
endmacro()
