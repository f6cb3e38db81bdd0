#pragma once

// Voxel grids made in code for the decomposition tests, and the invariants of §4.

#include "accrete/core/growing_field.h"
#include "accrete/core/platform.h"
#include "accrete/core/voxel_grid.h"

#include <functional>
#include <string>

namespace accrete::test {

// Every cell of a dims grid of width w (origin x = y centred, z = 0) whose centre satisfies
// `inside` becomes a voxel.
core::VoxelGrid gridOf(const Eigen::Vector3i& dims, double w,
                       const std::function<bool(const Eigen::Vector3d&)>& inside);

// The automatic plate for a grid: the hull of its bottom voxels' footprints plus `margin`.
core::Platform plateUnder(const core::VoxelGrid& grid, double margin);

// Test solids (mm, standing on z = 0, centred on x = y = 0) of §4's difficult kinds.
core::VoxelGrid archGrid(double w);         // two pillars and a lintel over an opening
core::VoxelGrid tGrid(double w);            // a column under a wide plate: overhangs all round
core::VoxelGrid hookGrid(double w);         // a column, an arm, and a tip hanging down from it
core::VoxelGrid torusGrid(double w);        // a ring standing on its edge
core::VoxelGrid hollowSphereGrid(double w); // a spherical shell around a sealed void
core::VoxelGrid cavityBoxGrid(double w);    // a block with a spherical cavity inside

// "" when every voxel with G = t > 1 has an AM-stable neighbour with 0 < G < t and every voxel
// with G = 1 is on the platform; otherwise the first offence.
std::string supportFreeViolation(const core::VoxelGrid& grid, const std::vector<int32_t>& layer);

// "" when no voxel of layer t is inside (Definition 3, eps in mm) the convex hull of the
// voxels with 0 < G < t and the platform; otherwise the first offence. Independent of the
// growth's own machinery: a fresh quickhull per layer in exact lattice coordinates.
std::string accessibilityViolation(const core::VoxelGrid& grid, const core::Platform& platform,
                                   const std::vector<int32_t>& layer, double eps);

} // namespace accrete::test
