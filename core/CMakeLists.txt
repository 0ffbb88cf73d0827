add_library(sens_core SHARED
  src/backend.cpp
  src/compare.cpp
  src/dynamics.cpp
  src/elements.cpp
  src/engine.cpp
  src/error.cpp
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
target_compile_definitions(sens_core
  PRIVATE SENS_BUILD_PLUGIN_DIR="${SENS_BUILD_PLUGIN_DIR}" SENS_INSTALL_PLUGIN_DIR="${SENS_INSTALL_PLUGIN_DIR}")
target_link_libraries(sens_core
  PUBLIC Eigen3::Eigen fmt::fmt
  PRIVATE sens_flags Boost::headers ${CMAKE_DL_LIBS})
set_target_properties(sens_core PROPERTIES OUTPUT_NAME sens VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS sens_core LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN "*.in" EXCLUDE)
install(FILES "${SENS_GENERATED_INCLUDE_DIR}/sens/version.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sens)
