add_executable(sens_cli sens/main.cpp sens/cli_input.cpp sens/cli_output.cpp)
target_link_libraries(sens_cli PRIVATE sens_core sens_flags CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
if(SENS_HAVE_OCP)
  target_sources(sens_cli PRIVATE sens/ocp_command.cpp)
  target_link_libraries(sens_cli PRIVATE sens_ocp)
else()
  target_sources(sens_cli PRIVATE sens/ocp_unavailable.cpp)  # `sens ocp` says IPOPT was missing
endif()
set_target_properties(sens_cli PROPERTIES OUTPUT_NAME sens
  BUILD_RPATH "${CMAKE_BINARY_DIR}/lib" INSTALL_RPATH "${CMAKE_INSTALL_FULL_LIBDIR}")
install(TARGETS sens_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
