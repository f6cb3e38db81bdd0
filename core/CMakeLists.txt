# accrete_core: the planning library. No OpenGL, no windows, no ImGui.

configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/accrete/core/version.h @ONLY)

# CGAL-heavy sources live in their own static library behind plain types, so that the slow
# CGAL headers are compiled in as few translation units as possible.
find_package(CGAL 5.5 REQUIRED)
include(CGAL_Eigen3_support) # the heat method's sparse solvers
add_library(accrete_cgal STATIC
  cgal/convex_hull.cpp
  cgal/geodesic.cpp
  cgal/repair.cpp
  cgal/trim.cpp
)
# Only the plain data types of core's headers are used here (no core functions).
target_include_directories(accrete_cgal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cgal
                                           ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(accrete_cgal PUBLIC Eigen3::Eigen PRIVATE CGAL::CGAL CGAL::Eigen3_support)
accrete_set_warnings(accrete_cgal)
if(ACCRETE_SANITIZE)
  # CGAL's templates instrumented and with full debug information take minutes and 4.5 GB per
  # file (trim.cpp: 378 s against 81 s); the sanitizers are for our code, so these thin
  # translation units into CGAL are compiled as in a release build.
  target_compile_options(accrete_cgal PRIVATE -fno-sanitize=all -g0)
endif()

# The 3MF package check before assimp reads it (mesh_io.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(minizip REQUIRED IMPORTED_TARGET minizip)

add_library(accrete_core STATIC
  src/bead_index.cpp
  src/convex_distance.cpp
  src/convex_front.cpp
  src/decomposition.cpp
  src/errors.cpp
  src/growing_field.cpp
  src/incremental_hull.cpp
  src/mesh.cpp
  src/child_process.cpp
  src/mesh_io.cpp
  src/mesh_repair.cpp
  src/mesh_validation.cpp
  src/model_cells.cpp
  src/model.cpp
  src/output_folder.cpp
  src/peeling_field.cpp
  src/plan.cpp
  src/plan_io.cpp
  src/cell_file.cpp
  src/cell_model.cpp
  src/platform.cpp
  src/ply.cpp
  src/print_head.cpp
  src/progress.cpp
  src/report.cpp
  src/resources.cpp
  src/robot_poses.cpp
  src/travel_moves.cpp
  src/table_gcode.cpp
  src/toolpaths.cpp
  src/triangle_bins.cpp
  src/ur5_kinematics.cpp
  src/urscript.cpp
  src/printed_material.cpp
  src/verify.cpp
  src/verify_input.cpp
  src/verify_motion.cpp
  src/verify_voxels.cpp
  src/voxel_grid.cpp
  src/working_surfaces.cpp
  src/voxelization.cpp
)
target_include_directories(accrete_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/include
)
target_link_libraries(accrete_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE accrete_cgal TBB::tbb assimp::assimp PkgConfig::minizip
)
accrete_set_warnings(accrete_core)
