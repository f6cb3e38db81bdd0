# accrete_render: one OpenGL 3.3 core renderer that draws a Scene into a framebuffer it owns,
# shared by the headless EGL path (PNG output) and the GLFW window path (GUI).

find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs imgproc)

add_library(accrete_render STATIC
  src/camera.cpp
  src/context.cpp
  src/context_glfw.cpp
  src/image.cpp
  src/renderer.cpp
  src/scene.cpp
)
if(ACCRETE_WITH_EGL)
  # EGL comes through libepoxy, which loads libEGL at run time: no link-time EGL dependency.
  target_sources(accrete_render PRIVATE src/context_egl.cpp)
  target_compile_definitions(accrete_render PRIVATE ACCRETE_RENDER_HAS_EGL=1)
endif()

target_include_directories(accrete_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(accrete_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(accrete_render
  PUBLIC accrete_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE accrete_shaders PkgConfig::EPOXY PkgConfig::GLFW3 ${OpenCV_LIBS}
)
accrete_set_warnings(accrete_render)
