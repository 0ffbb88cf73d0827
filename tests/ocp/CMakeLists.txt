# Optimal control (ocp/): LGR exactness, assembled derivatives, and solves of both problems.
sens_add_test(test_ocp_lgr SOURCES test_lgr.cpp LIBRARIES sens_ocp)
sens_add_test(test_ocp_derivatives SOURCES test_derivatives.cpp LIBRARIES sens_ocp)
sens_add_test(test_ocp_solve SOURCES test_solve.cpp LIBRARIES sens_ocp)

# `sens ocp solve`, driven through its CLI11 definition (the commands' library, so the test does
# not depend on how main.cpp wires them); loads the model plugins from the build tree.
sens_add_test(test_ocp_cli SOURCES test_ocp_cli.cpp LIBRARIES sens_cli_commands)
foreach(plugin sens_model_orbit_raising sens_model_shuttle_reentry)
  if(TARGET ${plugin})
    add_dependencies(test_ocp_cli ${plugin})
  endif()
endforeach()
