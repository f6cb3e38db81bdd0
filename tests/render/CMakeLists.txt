# Render tests: unit tests that need no OpenGL, and screenshot regression tests that render
# headless through EGL and compare with the goldens in golden/ (skipped without EGL).

# The golden comparison, shared with the application's command-line screenshot tests.
add_library(accrete_golden STATIC golden.cpp)
target_include_directories(accrete_golden PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accrete_golden PUBLIC accrete_render)
accrete_set_warnings(accrete_golden)

# The same comparison as a command: accrete_golden_check <actual> <golden> <failure-dir>.
add_executable(accrete_golden_check golden_check.cpp)
target_link_libraries(accrete_golden_check PRIVATE accrete_golden)
accrete_set_warnings(accrete_golden_check)

add_library(accrete_render_synthetic STATIC synthetic.cpp)
target_include_directories(accrete_render_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accrete_render_synthetic PUBLIC accrete_core)
accrete_set_warnings(accrete_render_synthetic)

add_executable(accrete_render_tests
  test_camera.cpp
  test_image.cpp
  test_scene.cpp
  test_shaders.cpp
)
target_link_libraries(accrete_render_tests PRIVATE
  accrete_render accrete_shaders accrete_golden accrete_render_synthetic accrete_test_support
  GTest::gtest_main)
accrete_set_warnings(accrete_render_tests)
gtest_discover_tests(accrete_render_tests
  PROPERTIES LABELS render
  DISCOVERY_TIMEOUT 60
)

add_executable(accrete_render_screenshots screenshot_test.cpp)
target_link_libraries(accrete_render_screenshots PRIVATE
  accrete_render accrete_golden accrete_render_synthetic)
accrete_set_warnings(accrete_render_screenshots)
add_test(NAME render_screenshots
  COMMAND accrete_render_screenshots
    ${CMAKE_CURRENT_SOURCE_DIR}/golden ${CMAKE_CURRENT_BINARY_DIR}/screenshot-failures
)
set_tests_properties(render_screenshots PROPERTIES
  SKIP_RETURN_CODE 77
  LABELS "screenshot;render"
  TIMEOUT 120
)

# Not a test: voxel layer build and draw timings on a synthetic ~0.5 M voxel grid.
add_executable(accrete_render_bench render_bench.cpp)
target_link_libraries(accrete_render_bench PRIVATE accrete_render accrete_render_synthetic)
accrete_set_warnings(accrete_render_bench)

# The window path: needs a display, so CTest runs it under Xvfb when xvfb-run is installed.
add_executable(accrete_render_window_test window_test.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ACCRETE_TEST_EPOXY REQUIRED IMPORTED_TARGET epoxy) # reads the back buffer
target_link_libraries(accrete_render_window_test PRIVATE
  accrete_render accrete_render_synthetic PkgConfig::ACCRETE_TEST_EPOXY)
accrete_set_warnings(accrete_render_window_test)
find_program(ACCRETE_XVFB_RUN xvfb-run)
if(ACCRETE_XVFB_RUN)
  add_test(NAME render_window
    COMMAND ${ACCRETE_XVFB_RUN} -a -s "-screen 0 640x480x24" $<TARGET_FILE:accrete_render_window_test>)
else()
  add_test(NAME render_window COMMAND accrete_render_window_test)
endif()
set_tests_properties(render_window PROPERTIES
  SKIP_RETURN_CODE 77
  LABELS "gui;render"
  TIMEOUT 60
)
