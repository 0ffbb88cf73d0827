# sens_ocp: flipped-Radau pseudospectral optimal control solved with IPOPT (docs/ocp.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

add_library(sens_ocp SHARED
  src/lgr.cpp
  src/problems.cpp
  src/solution.cpp
  src/solver.cpp
  src/warm_start.cpp
  src/transcription.cpp)
add_library(sens::ocp ALIAS sens_ocp)
target_include_directories(sens_ocp PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sens_ocp PUBLIC sens_core PRIVATE sens_flags PkgConfig::IPOPT)
set_target_properties(sens_ocp PROPERTIES OUTPUT_NAME sens_ocp VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
install(TARGETS sens_ocp LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
