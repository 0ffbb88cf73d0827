# The installed SDK as a user outside the tree sees it: install sens from the build tree
# into a prefix outside it, configure and build the examples (examples/drag_model,
# examples/stm_program) and a backend (tests/sdk/rk4_backend) against that prefix with fresh CMake
# runs, run them with the installed `sens`, then move the prefix and run it again. Every command
# runs with an empty SENS_PLUGIN_PATH, from a folder outside the build tree.
#
#   cmake -DSOURCE_DIR=<repository> -DBINARY_DIR=<build tree> -DWORK_DIR=<scratch folder> -DLIBDIR=lib
#         -DGENERATOR=<generator> [-DMAKE_PROGRAM=<ninja>] -DCXX_COMPILER=<c++>
#         [-DCXX_LAUNCHER=<ccache>] [-DCXX_FLAGS=<flags>] [-DLINKER_FLAGS=<flags>]
#         [-DHAVE_CUDA=ON|OFF] -P check_sdk.cmake
cmake_minimum_required(VERSION 3.24)
foreach(v SOURCE_DIR BINARY_DIR WORK_DIR GENERATOR CXX_COMPILER LIBDIR)
  if(NOT ${v})
    message(FATAL_ERROR "check_sdk.cmake: -D${v}=... is required")
  endif()
endforeach()

set(ENV{SENS_PLUGIN_PATH} "")
unset(ENV{LD_LIBRARY_PATH})
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
string(TIMESTAMP sdk_start "%s")

# sdk_run(<what> <folder> <command>...): runs the command in <folder>; a nonzero exit status fails
# the test with its output. The output is left in sdk_out.
function(sdk_run what dir)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY "${dir}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  string(TIMESTAMP t1 "%s")
  math(EXPR dt "${t1} - ${t0}")
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " shown "${ARGN}")
    message(FATAL_ERROR "${what} failed (exit status ${rc}) in ${dir}:\n  ${shown}\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok (${dt} s)")
  set(sdk_out "${out}${err}" PARENT_SCOPE)
endfunction()

# sdk_expect(<what> <text> <regex>...): each regex must match somewhere in <text>.
function(sdk_expect what text)
  foreach(re IN LISTS ARGN)
    if(NOT text MATCHES "${re}")
      message(FATAL_ERROR "${what}: expected to find '${re}' in:\n${text}")
    endif()
  endforeach()
endfunction()

# sdk_contains(<what> <text> <yes|no> <string>): <text> must (yes) or must not (no) contain <string>.
function(sdk_contains what text mode string)
  string(FIND "${text}" "${string}" at)
  if(mode STREQUAL "yes" AND at EQUAL -1)
    message(FATAL_ERROR "${what}: expected to find '${string}' in:\n${text}")
  elseif(mode STREQUAL "no" AND NOT at EQUAL -1)
    message(FATAL_ERROR "${what}: '${string}' should not be in:\n${text}")
  endif()
endfunction()

# 1. The install.
sdk_run("install into ${prefix}" "${WORK_DIR}" "${CMAKE_COMMAND}" --install "${BINARY_DIR}" --prefix "${prefix}")

# 2. The projects, copied out of the tree and built as a user builds them, against the prefix only
#    (no package registry, so nothing but CMAKE_PREFIX_PATH can provide sens).
set(configure_args -G "${GENERATOR}" -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
                   -DCMAKE_BUILD_TYPE=Release -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
                   -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON
                   "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
if(MAKE_PROGRAM)
  list(APPEND configure_args -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
if(CXX_LAUNCHER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER})
endif()
if(LINKER_FLAGS)
  list(APPEND configure_args "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}" "-DCMAKE_MODULE_LINKER_FLAGS=${LINKER_FLAGS}")
endif()
file(COPY "${SOURCE_DIR}/examples/drag_model" "${SOURCE_DIR}/examples/stm_program" "${SOURCE_DIR}/tests/sdk/rk4_backend"
     DESTINATION "${WORK_DIR}" PATTERN build EXCLUDE)
foreach(project drag_model stm_program rk4_backend)
  set(dir "${WORK_DIR}/${project}")
  sdk_run("configure ${project}" "${dir}" "${CMAKE_COMMAND}" -S . -B build ${configure_args})
  file(STRINGS "${dir}/build/CMakeCache.txt" sens_dir REGEX "^sens_DIR:")
  if(NOT sens_dir STREQUAL "sens_DIR:PATH=${prefix}/${LIBDIR}/cmake/sens")
    message(FATAL_ERROR "${project} found sens elsewhere than in ${prefix}: ${sens_dir}")
  endif()
  sdk_run("build ${project}" "${dir}" "${CMAKE_COMMAND}" --build build)
  # sens::core's usage requirements reach every compile: C++20 and no FMA contraction.
  file(READ "${dir}/build/compile_commands.json" commands)
  sdk_expect("${project}: the compile commands" "${commands}" "-ffp-contract=off" "-std=(c|gnu)\\+\\+20")
endforeach()
set(sens "${prefix}/bin/sens")
set(orbit --elements a=6778.137,e=0,i=51.6,raan=0,argp=0,nu=0 --tof 5553.6)  # one revolution at 400 km

# 3. The drag model with every backend: the exact ones agree, `cuda` is unavailable without a GPU.
sdk_run("sens validate --model ./build/sens-model-drag.so" "${WORK_DIR}/drag_model"
        "${sens}" validate --model ./build/sens-model-drag.so --backends all --order 2 ${orbit})
message(STATUS "${sdk_out}")
sdk_expect("sens validate (drag)" "${sdk_out}" "variational" "dual" "hyperdual" "parallel" "finite-difference"
           "complex-step")
if(HAVE_CUDA)
  sdk_expect("sens validate (drag)" "${sdk_out}" "cuda[^\n]*unavailable")
endif()

# 4. The program: two_body (Hamiltonian, det = 1 to rounding) and the drag model (det < 1: about
#    1 - 6.3e-6 over this revolution by Liouville's formula, examples/drag_model/drag.hpp).
sdk_run("stm_program (two_body)" "${WORK_DIR}/stm_program" ./build/stm_program)
message(STATUS "${sdk_out}")
sdk_expect("stm_program (two_body)" "${sdk_out}" "two_body with variational"
           "1 - det\\(STM\\) = -?[0-9]\\.[0-9]+e-(09|1[0-9])")
sdk_run("stm_program (drag)" "${WORK_DIR}/stm_program" ./build/stm_program ../drag_model/build/sens-model-drag.so dual)
message(STATUS "${sdk_out}")
sdk_expect("stm_program (drag)" "${sdk_out}" "drag with dual" "1 - det\\(STM\\) = 6\\.[0-9]+e-06")
string(REGEX MATCH "1 - det\\(STM\\) = (6)\\.([0-9][0-9])" _ "${sdk_out}")
if(CMAKE_MATCH_2 LESS 20 OR CMAKE_MATCH_2 GREATER 50)
  message(FATAL_ERROR "stm_program (drag): 1 - det(STM) should be about 6.35e-06 (Liouville's formula):\n${sdk_out}")
endif()

# 5. The backend, loaded by path, on an installed model found by name.
sdk_run("sens propagate --backend ./build/sens-backend-rk4.so" "${WORK_DIR}/rk4_backend"
        "${sens}" propagate --model two_body --backend ./build/sens-backend-rk4.so --order 0 --option steps=4000
        ${orbit} --json -)
sdk_expect("sens propagate (rk4)" "${sdk_out}" "\"backend\": *\"rk4\"" "\"xf\"")

# 6. A user plugin installed into the prefix is found by name, without SENS_PLUGIN_PATH.
sdk_run("install the drag model into ${prefix}" "${WORK_DIR}/drag_model" "${CMAKE_COMMAND}" --install build --prefix
        "${prefix}")
sdk_run("sens list" "${WORK_DIR}" "${sens}" list)
sdk_contains("sens list: the search path" "${sdk_out}" yes "plugins on ${prefix}/${LIBDIR}/sens/plugins:\n")
sdk_expect("sens list" "${sdk_out}" "model +two_body" "backend +variational" "model +drag")
sdk_run("sens list --json" "${WORK_DIR}" "${sens}" list --json)
sdk_contains("sens list --json" "${sdk_out}" yes "\"${prefix}/${LIBDIR}/sens/plugins/sens-model-drag.so\"")
sdk_contains("sens list --json" "${sdk_out}" yes "\"${prefix}/${LIBDIR}/sens/plugins/sens-model-two_body.so\"")
sdk_contains("sens list: the installed sens must not search the build tree" "${sdk_out}" no "${BINARY_DIR}")

# 7. The prefix moved: `sens` still runs (RPATH $ORIGIN/../lib) and finds the moved plugins.
set(moved "${WORK_DIR}/moved/prefix")
file(MAKE_DIRECTORY "${WORK_DIR}/moved")
file(RENAME "${prefix}" "${moved}")
sdk_run("sens list (moved prefix)" "${WORK_DIR}" "${moved}/bin/sens" list)
sdk_contains("sens list (moved prefix): the search path" "${sdk_out}" yes
             "plugins on ${moved}/${LIBDIR}/sens/plugins:\n")
sdk_run("sens list --json (moved prefix)" "${WORK_DIR}" "${moved}/bin/sens" list --json)
sdk_contains("sens list --json (moved prefix)" "${sdk_out}" yes
             "\"${moved}/${LIBDIR}/sens/plugins/sens-model-drag.so\"")
sdk_contains("sens list: the moved sens must not search the old prefix" "${sdk_out}" no "${prefix}/")
sdk_run("sens validate --model drag (moved prefix)" "${WORK_DIR}" "${moved}/bin/sens" validate --model drag
        --backends variational,dual,hyperdual --order 2 ${orbit})

string(TIMESTAMP sdk_end "%s")
math(EXPR sdk_seconds "${sdk_end} - ${sdk_start}")
message(STATUS "the installed SDK works (${sdk_seconds} s); removing ${WORK_DIR}")
file(REMOVE_RECURSE "${WORK_DIR}")
