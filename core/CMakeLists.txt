add_library(sens_core SHARED
  src/backend.cpp
  src/compare.cpp
  src/dynamics.cpp
  src/elements.cpp
  src/engine.cpp
  src/error.cpp
  src/integrate.cpp
  src/parse.cpp
  src/registry.cpp
  src/uncertainty.cpp
  src/validation.cpp)
add_library(sens::core ALIAS sens_core)
# sens/version.hpp: the version and the plugin ABI number, from the project's one definition.
set(SENS_GENERATED_INCLUDE_DIR "${CMAKE_BINARY_DIR}/generated/include" CACHE INTERNAL "")
configure_file(include/sens/version.hpp.in "${SENS_GENERATED_INCLUDE_DIR}/sens/version.hpp" @ONLY)
target_include_directories(sens_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${SENS_GENERATED_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# What every user of sens inherits, in the tree and from the installed package (sens::core): C++20
# and no floating-point contraction, which keeps the exact backends bit-identical (see
# cmake/SensWarnings.cmake); CUDA code likewise without fused multiply-adds.
target_compile_features(sens_core PUBLIC cxx_std_20)
target_compile_options(sens_core PUBLIC $<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>
                                        $<$<COMPILE_LANGUAGE:CUDA>:--fmad=false>)
# Per-CPU copies of the hot host functions (SENS_HOST_CLONES, config.hpp; cmake/SensWarnings.cmake
# decides whether the compiler can), for every user of sens::core alike.
if(SENS_CPU_DISPATCH_ACTIVE)
  target_compile_definitions(sens_core PUBLIC SENS_CPU_DISPATCH)
endif()
# The registry uses the build tree's plugins only while this libsens is the build tree's; an
# installed one finds <its own folder>/sens/plugins at run time (core/src/registry.cpp).
target_compile_definitions(sens_core
  PRIVATE SENS_BUILD_LIB_DIR="${CMAKE_LIBRARY_OUTPUT_DIRECTORY}" SENS_BUILD_PLUGIN_DIR="${SENS_BUILD_PLUGIN_DIR}")
target_link_libraries(sens_core
  PUBLIC Eigen3::Eigen fmt::fmt
  PRIVATE sens_flags Boost::headers ${CMAKE_DL_LIBS})
set_target_properties(sens_core PROPERTIES
  OUTPUT_NAME sens EXPORT_NAME core VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS sens_core EXPORT sensTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN "*.in" EXCLUDE)
install(FILES "${SENS_GENERATED_INCLUDE_DIR}/sens/version.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sens)
