# The accrete binary: the command line (plan, render) and the inspection GUI.

find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
# Debian's libimgui-dev ships a static library with the GLFW and OpenGL 3 backends inside; its
# pkg-config file brings the stb libraries it is built on.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_path(IMGUI_BACKENDS_DIR NAMES imgui_impl_glfw.h PATHS ${IMGUI_INCLUDE_DIRS} PATH_SUFFIXES backends REQUIRED)

add_executable(accrete
  main.cpp
  cli_options.cpp
  command_gui.cpp
  command_plan.cpp
  command_render.cpp
  command_verify.cpp
  terminal_progress.cpp
  views.cpp
  gui/inspector.cpp
  gui/plan_runner.cpp
  gui/script.cpp
)
target_include_directories(accrete SYSTEM PRIVATE ${IMGUI_BACKENDS_DIR})
target_compile_definitions(accrete PRIVATE
  ACCRETE_SOURCE_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  ACCRETE_INSTALL_ASSETS_DIR="${CMAKE_INSTALL_PREFIX}/share/accrete/assets"
)
target_link_libraries(accrete PRIVATE accrete_core accrete_render PkgConfig::IMGUI PkgConfig::GLFW3 ${CMAKE_DL_LIBS})
set_target_properties(accrete PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
accrete_set_warnings(accrete)

install(TARGETS accrete RUNTIME DESTINATION bin)
install(FILES ${PROJECT_SOURCE_DIR}/assets/hook.stl DESTINATION share/accrete/assets)
