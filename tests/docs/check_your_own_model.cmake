# The your-own-model tutorial (docs/tutorials/your-own-model) as its reader follows it, the way
# tests/sdk/check_sdk.cmake tests the installed SDK: install sens from the build tree into a prefix
# outside it, copy the tutorial's project out of the tree, configure and build it against that
# prefix with a fresh CMake run, then run the commands of the page's block marked
# `<!-- test: run in the project folder -->` with the installed `sens`, each of which must succeed;
# finally install the plugin into the prefix and find it by name. Every command runs with an empty
# SENS_PLUGIN_PATH.
#
#   cmake -DSOURCE_DIR=<repository> -DBINARY_DIR=<build tree> -DWORK_DIR=<scratch folder> -DLIBDIR=lib
#         -DGENERATOR=<generator> [-DMAKE_PROGRAM=<ninja>] -DCXX_COMPILER=<c++>
#         [-DCXX_LAUNCHER=<ccache>] [-DCXX_FLAGS=<flags>] [-DLINKER_FLAGS=<flags>] -P check_your_own_model.cmake
cmake_minimum_required(VERSION 3.24)
foreach(v SOURCE_DIR BINARY_DIR WORK_DIR GENERATOR CXX_COMPILER LIBDIR)
  if(NOT ${v})
    message(FATAL_ERROR "check_your_own_model.cmake: -D${v}=... is required")
  endif()
endforeach()

set(ENV{SENS_PLUGIN_PATH} "")
unset(ENV{LD_LIBRARY_PATH})
set(tutorial "${SOURCE_DIR}/docs/tutorials/your-own-model")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}/project")
set(prefix "${WORK_DIR}/prefix")
set(project "${WORK_DIR}/project")

# run(<what> <folder> <command>...): a nonzero exit status fails the test with the output, which is
# left in run_out.
function(run what dir)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY "${dir}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " shown "${ARGN}")
    message(FATAL_ERROR "${what} failed (exit status ${rc}) in ${dir}:\n  ${shown}\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok")
  set(run_out "${out}${err}" PARENT_SCOPE)
endfunction()

# 1. The install.
run("install into ${prefix}" "${WORK_DIR}" "${CMAKE_COMMAND}" --install "${BINARY_DIR}" --prefix "${prefix}")

# 2. The project, as the page has it, built against the prefix only.
file(COPY "${tutorial}/CMakeLists.txt" "${tutorial}/lunar_perturbation.hpp" DESTINATION "${project}")
set(configure_args -G "${GENERATOR}" -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
                   -DCMAKE_BUILD_TYPE=Release -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
                   -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
if(MAKE_PROGRAM)
  list(APPEND configure_args -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
if(CXX_LAUNCHER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER})
endif()
if(LINKER_FLAGS)
  list(APPEND configure_args "-DCMAKE_MODULE_LINKER_FLAGS=${LINKER_FLAGS}")
endif()
run("configure the tutorial's project" "${project}" "${CMAKE_COMMAND}" -S . -B build ${configure_args})
run("build the tutorial's project" "${project}" "${CMAKE_COMMAND}" --build build)

# 3. The page's commands, backslash continuations joined, `sens` being the installed one.
file(READ "${tutorial}/README.md" page)
string(FIND "${page}" "<!-- test: run in the project folder -->" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${tutorial}/README.md has no block marked <!-- test: run in the project folder -->")
endif()
string(SUBSTRING "${page}" ${at} -1 page)
string(FIND "${page}" "```sh\n" open)
math(EXPR open "${open} + 6")
string(SUBSTRING "${page}" ${open} -1 page)
string(FIND "${page}" "```" close)
string(SUBSTRING "${page}" 0 ${close} block)
string(REPLACE "\\\n" " " block "${block}")
string(REPLACE "\n" ";" lines "${block}")
set(commands 0)
foreach(line IN LISTS lines)
  if(line STREQUAL "")
    continue()
  endif()
  separate_arguments(argv UNIX_COMMAND "${line}")
  list(POP_FRONT argv program)
  if(NOT program STREQUAL "sens")
    message(FATAL_ERROR "the tutorial's block runs '${program}', which this test does not know: ${line}")
  endif()
  run("${line}" "${project}" "${prefix}/bin/sens" ${argv})
  message(STATUS "${run_out}")
  if(line MATCHES "^sens validate" AND NOT run_out MATCHES "all exact backends agree")
    message(FATAL_ERROR "sens validate did not report that the exact backends agree:\n${run_out}")
  endif()
  math(EXPR commands "${commands} + 1")
endforeach()
if(commands EQUAL 0)
  message(FATAL_ERROR "the tutorial's marked block has no command")
endif()
file(READ "${project}/wrt.json" wrt)
string(JSON dxf_dp_rows LENGTH "${wrt}" dxf_dp)
if(NOT dxf_dp_rows EQUAL 6)
  message(FATAL_ERROR "propagate --wrt mu_moon wrote no 6 x 1 dxf_dp:\n${wrt}")
endif()

# 4. Installed into the prefix, the plugin is found by name.
run("install the plugin into ${prefix}" "${project}" "${CMAKE_COMMAND}" --install build --prefix "${prefix}")
run("sens list" "${WORK_DIR}" "${prefix}/bin/sens" list)
if(NOT run_out MATCHES "model +lunar_perturbation +n=6 m=0 mu=398600.4418 \\[km\\^3/s\\^2\\] mu_moon=4902.800066")
  message(FATAL_ERROR "sens list does not show the installed plugin with its parameters:\n${run_out}")
endif()

message(STATUS "the tutorial works; removing ${WORK_DIR}")
file(REMOVE_RECURSE "${WORK_DIR}")
