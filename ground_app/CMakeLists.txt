# The ground side: model (plain C++: no gRPC, no ImGui), link (RoverLink + its gRPC
# implementation, the mission runner), headless (CLI11 subcommands), console (the operator
# console's model) and ui (its window).
add_subdirectory(model)
add_subdirectory(importer)
add_subdirectory(link)
add_subdirectory(headless)
# The operator console: its model (plain C++) and its window (ImGui + GLFW + OpenGL).
add_subdirectory(console)
if(TERRAMESH_BUILD_GUI)
  add_subdirectory(ui)
endif()
# ground_app with no subcommand opens the console.
if(TARGET tm_ground_ui)
  target_link_libraries(ground_app PRIVATE tm_ground_ui)
  target_compile_definitions(ground_app PRIVATE TERRAMESH_HAS_GUI=1)
endif()
