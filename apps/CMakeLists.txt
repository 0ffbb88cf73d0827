# The `sens` command-line tool. The commands live in a static library so that tests can drive
# them through their CLI11 definitions (tests/ocp/test_ocp_cli.cpp).
add_library(sens_cli_commands STATIC
  sens/batch_input.cpp
  sens/cli_input.cpp
  sens/gnuplot.cpp
  sens/list_command.cpp
  sens/output_file.cpp
  sens/propagate_command.cpp
  sens/result_format.cpp
  sens/run_control.cpp
  sens/terminal_text.cpp
  sens/uncertainty_command.cpp
  sens/validate_command.cpp)
target_include_directories(sens_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sens)
target_link_libraries(sens_cli_commands
  PUBLIC sens_core CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE sens_flags)
if(SENS_HAVE_OCP)
  target_sources(sens_cli_commands PRIVATE sens/ocp_command.cpp sens/ocp_json.cpp sens/ocp_plots.cpp)
  target_link_libraries(sens_cli_commands PUBLIC sens_ocp)
else()
  target_sources(sens_cli_commands PRIVATE sens/ocp_unavailable.cpp)  # `sens ocp` says IPOPT was missing
endif()

add_executable(sens_cli sens/main.cpp)
target_link_libraries(sens_cli PRIVATE sens_cli_commands sens_flags)
# The tool parses, checks and formats; the propagations run in the plugins. -O2 instead of the
# Release -O3 compiles its parsers and formatters a quarter faster and runs no hot loop slower.
foreach(t sens_cli_commands sens_cli)
  target_compile_options(${t} PRIVATE $<$<CONFIG:Release>:-O2>)
endforeach()
# Installed, `sens` finds libsens relative to itself ($ORIGIN/../lib), so a moved prefix still runs;
# libsens then finds the prefix's plugins next to itself (core/src/registry.cpp).
file(RELATIVE_PATH sens_bin_to_lib "/sens_prefix/${CMAKE_INSTALL_BINDIR}" "/sens_prefix/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(sens_cli PROPERTIES OUTPUT_NAME sens EXPORT_NAME sens INSTALL_RPATH "$ORIGIN/${sens_bin_to_lib}")
install(TARGETS sens_cli EXPORT sensTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# What a user needs to run sens: the tool and every plugin, without the tests and benchmarks
# (`cmake --build build --target sens_tools`, the README's first command).
get_property(sens_tools_plugins GLOBAL PROPERTY SENS_PLUGIN_TARGETS)
add_custom_target(sens_tools)
add_dependencies(sens_tools sens_cli ${sens_tools_plugins})
