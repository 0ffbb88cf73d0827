# Models are header-only: one templated struct per model, written once for every scalar type.
# Installed and exported as sens::models (the headers under sens/models/, beside sens::core's).
add_library(sens_models INTERFACE)
add_library(sens::models ALIAS sens_models)
set_target_properties(sens_models PROPERTIES EXPORT_NAME models)
target_include_directories(sens_models INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sens_models INTERFACE sens_core)
install(TARGETS sens_models EXPORT sensTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
