#pragma once

// Small scenes made in code, shared by the screenshot test, the unit tests and the benchmark.

#include "accrete/core/mesh.h"
#include "accrete/core/platform.h"
#include "accrete/core/voxel_grid.h"

#include <Eigen/Core>

#include <functional>

namespace accrete::synthetic {

// An axis-aligned box as 12 outward-facing triangles.
core::TriangleMesh box(const Eigen::Vector3d& min, const Eigen::Vector3d& max);

// Several meshes appended into one (indices offset).
core::TriangleMesh merge(std::initializer_list<core::TriangleMesh> parts);

// A stepped tower standing on z = 0 with a ledge that overhangs: three stacked boxes.
core::TriangleMesh steppedShape();

// A UV sphere of the given radius, resting on z = 0.
core::TriangleMesh sphere(double radius, int slices, int stacks);

// A rectangular plate of half extent halfX x halfY around the origin.
core::Platform rectanglePlatform(double halfX, double halfY, double thickness = 2.0);

// A grid of dims cells of width w with its bottom on z = 0, centred on x = y = 0, holding a
// voxel in every cell where solid(i, j, k) is true.
core::VoxelGrid voxelGrid(const Eigen::Vector3i& dims, double width,
                          const std::function<bool(int, int, int)>& solid);

// A stepped pyramid with a bridge and a hole: a voxel scene with every face direction exposed.
core::VoxelGrid pyramidGrid();

} // namespace accrete::synthetic
