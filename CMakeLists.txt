cmake_minimum_required(VERSION 3.24)
project(sens VERSION 0.1.0 DESCRIPTION "Sensitivities (STM/STT) of trajectories with interchangeable derivative backends" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SENS_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SENS_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(SENS_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)
option(SENS_CPU_DISPATCH
       "Compile the integrator's stage loops and the models' derivative-scalar right-hand sides for AVX-512F, AVX2 and baseline x86-64, picked at load time (where the compiler supports target_clones)"
       ON)
option(SENS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SENS_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
option(SENS_WITH_CUDA "Build the CUDA backend when nvcc is found" ON)
option(SENS_WITH_OCP "Build the optimal-control part (ocp/, `sens ocp`) when IPOPT is found" ON)
set(SENS_WITH_PYTHON AUTO CACHE STRING
    "The Python package `import sens` (python/, docs/python.md): AUTO builds it when Debian's python3, its headers, numpy and pybind11 are found; ON requires them; OFF skips it")
set_property(CACHE SENS_WITH_PYTHON PROPERTY STRINGS AUTO ON OFF)

# The plugin ABI version: bump it whenever Dynamics, SensitivityBackend, Problem, Result or the
# plugin entry change (it names the inline namespace, see core/include/sens/version.hpp.in).
set(SENS_ABI_VERSION 4)

include(GNUInstallDirs)
include(cmake/SensWarnings.cmake)
include(cmake/SensPlugins.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED CONFIG)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# CUDA is enabled only when a compiler is found, so a machine without nvcc still builds the rest.
set(SENS_HAVE_CUDA OFF)
if(SENS_WITH_CUDA)
  include(CheckLanguage)
  if(NOT DEFINED CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90)
    endif()
    enable_language(CUDA)
    find_package(CUDAToolkit)
    if(CUDAToolkit_FOUND)
      set(SENS_HAVE_CUDA ON)
    endif()
  endif()
endif()
message(STATUS "sens: CUDA backend ${SENS_HAVE_CUDA}")

# Where plugins land in the build tree and in an install (relative to the prefix). The loader
# searches, after SENS_PLUGIN_PATH, the build tree's folder when libsens runs from the build tree,
# else <the folder of libsens>/sens/plugins, found at run time (core/src/registry.cpp): an
# installed prefix may be moved.
set(SENS_BUILD_PLUGIN_DIR "${CMAKE_BINARY_DIR}/plugins")
set(SENS_INSTALL_PLUGINDIR "${CMAKE_INSTALL_LIBDIR}/sens/plugins")
set(SENS_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/sens")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

add_subdirectory(core)
add_subdirectory(models)
add_subdirectory(backends)
add_subdirectory(plugins)
# The optimal-control part needs IPOPT (Debian: coinor-libipopt-dev); without it the engine, the
# backends and the rest of the CLI build, and `sens ocp` says that it was left out.
set(SENS_HAVE_OCP OFF)
if(SENS_WITH_OCP)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(SENS_IPOPT_PROBE QUIET ipopt)
  endif()
  if(SENS_IPOPT_PROBE_FOUND)
    add_subdirectory(ocp)
    set(SENS_HAVE_OCP ON)
  else()
    message(WARNING "sens: IPOPT not found (pkg-config ipopt; Debian: coinor-libipopt-dev): ocp/ and `sens ocp` are not built")
  endif()
endif()
add_subdirectory(apps)

# The installed package: `cmake --install build --prefix P` gives P/<libdir>/cmake/sens, found
# with find_package(sens CONFIG): the exported targets (sens::core, sens::models, sens::sens), the
# plugin functions and the version of project() above (the one definition version.hpp has too).
# Every path in it is relative, and the tool and the plugins find libsens relative to themselves
# ($ORIGIN), so the prefix may be moved. Tested from an install by tests/sdk.
include(CMakePackageConfigHelpers)
install(EXPORT sensTargets NAMESPACE sens:: DESTINATION ${SENS_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/sensConfig.cmake.in "${CMAKE_BINARY_DIR}/generated/sensConfig.cmake"
                              INSTALL_DESTINATION ${SENS_INSTALL_CMAKEDIR}
                              PATH_VARS SENS_INSTALL_PLUGINDIR CMAKE_INSTALL_INCLUDEDIR)
# Before 1.0 a minor release may change the API: 0.1.x accepts a request for 0.1, not for 0.2.
write_basic_package_version_file("${CMAKE_BINARY_DIR}/generated/sensConfigVersion.cmake"
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/generated/sensConfig.cmake" "${CMAKE_BINARY_DIR}/generated/sensConfigVersion.cmake"
              cmake/SensPlugins.cmake
        DESTINATION ${SENS_INSTALL_CMAKEDIR})
if(SENS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
include(cmake/SensPython.cmake)
sens_find_python()
if(SENS_HAVE_PYTHON)
  add_subdirectory(python)
endif()
if(SENS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
