# The console's window: drawing only (ImGui + GLFW + OpenGL 3.3 core); the model is
# ground_app/console. Debian's libimgui-dev ships the GLFW and OpenGL 3 backends in the library.
tm_add_library(tm_ground_ui
  SOURCES console_window.cpp
  DEPS tm_ground_console
  PRIVATE_DEPS PkgConfig::IMGUI glfw OpenGL::GL)
# The headers of Debian's imgui are not warning-clean under -Wpedantic -Wconversion.
target_include_directories(tm_ground_ui SYSTEM PRIVATE ${IMGUI_INCLUDE_DIRS})
