find_package(GTest REQUIRED)
include(GoogleTest)

# Solids made in code and writers for every input format, shared by the tests and tools.
add_library(accrete_test_support STATIC support/shapes.cpp support/temp_dir.cpp support/voxel_shapes.cpp)
target_include_directories(accrete_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(accrete_test_support PUBLIC accrete_core)
accrete_set_warnings(accrete_test_support)

add_executable(accrete_core_tests
  core/convex_front_test.cpp
  core/decomposition_test.cpp
  core/toolpaths_test.cpp
  core/working_surfaces_test.cpp
  core/mesh_io_test.cpp
  core/mesh_validation_test.cpp
  core/model_test.cpp
  core/cell_test.cpp
  core/platform_test.cpp
  core/ply_test.cpp
  core/robot_poses_test.cpp
  core/table_gcode_test.cpp
  core/ur5_kinematics_test.cpp
  core/voxelization_test.cpp
  core/verify_test.cpp
  core/convex_distance_test.cpp
  core/urscript_test.cpp
  core/model_cells_test.cpp
  core/plan_bounds_test.cpp
  core/mesh_repair_test.cpp
  core/child_process_test.cpp
)
target_link_libraries(accrete_core_tests PRIVATE accrete_test_support accrete_cgal TBB::tbb GTest::gtest_main)
accrete_set_warnings(accrete_core_tests)
gtest_discover_tests(accrete_core_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# Writes assets/hook.stl, the bundled default model (see assets/README.md).
add_executable(make_default_model tools/make_default_model.cpp)
target_link_libraries(make_default_model PRIVATE accrete_test_support)
accrete_set_warnings(make_default_model)

# Benchmarks print figures and never fail on timing; they are not registered with CTest.
add_executable(bench_voxelize bench/bench_voxelize.cpp)
target_link_libraries(bench_voxelize PRIVATE accrete_core)
accrete_set_warnings(bench_voxelize)
add_executable(bench_decompose bench/bench_decompose.cpp)
target_link_libraries(bench_decompose PRIVATE accrete_core)
accrete_set_warnings(bench_decompose)
add_executable(bench_surfaces bench/bench_surfaces.cpp)
target_link_libraries(bench_surfaces PRIVATE accrete_core)
accrete_set_warnings(bench_surfaces)
add_executable(bench_toolpaths bench/bench_toolpaths.cpp)
target_link_libraries(bench_toolpaths PRIVATE accrete_core)
accrete_set_warnings(bench_toolpaths)
add_executable(bench_robot bench/bench_robot.cpp)
target_link_libraries(bench_robot PRIVATE accrete_core)
accrete_set_warnings(bench_robot)
add_executable(bench_verify bench/bench_verify.cpp)
target_link_libraries(bench_verify PRIVATE accrete_core)
accrete_set_warnings(bench_verify)

if(TARGET accrete)
  add_subdirectory(cli)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
