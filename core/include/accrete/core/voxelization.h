#pragma once

#include "accrete/core/mesh.h"
#include "accrete/core/progress.h"
#include "accrete/core/voxel_grid.h"

#include <cstdint>
#include <optional>

namespace accrete::core {

struct VoxelizeOptions {
  double nozzle = 1.0;              // nozzle diameter d, mm
  std::optional<double> voxelWidth; // w, mm; default 0.8 d (§6.2.1: one step of G ~ 1.25 w)
  std::optional<double> hollow;     // keep only voxels within this distance of the surface
  int64_t maxVoxels = 20'000'000;   // refuse larger grids instead of exhausting memory
  // Pads (padCells) under the undersides at most this high (mm); < 0: two layer heights, 0: none.
  double padHeight = -1.0;

  double width() const { return voxelWidth ? *voxelWidth : 0.8 * nozzle; }
};

// Conservative voxelization (§4.1, H ⊂ H~): a cell is a voxel when its cube overlaps the solid,
// that is when the cube meets the surface or its centre is inside. The grid's bottom face lies
// on the lowest point of the mesh and the grid is centred on the mesh in x and y.
// Throws Error when the options are invalid or the voxel count exceeds maxVoxels.
VoxelGrid computeVoxelization(const TriangleMesh& mesh, const VoxelizeOptions& options = {},
                              Progress* progress = nullptr);

// The pads under the part's low undersides: in each column whose lowest voxel stands at most
// `height` (mm) above the plate, but not on it, the empty cells below it. The first layers grow
// from the plate, so a bead laid over such a gap would rest on nothing nearer than the plate;
// the pads are printed as support instead. With `plate` (a fixed plate's width and depth,
// centred on the origin), only the columns over it.
std::vector<Eigen::Vector3i> padCells(const VoxelGrid& grid, double height,
                                      const std::optional<Eigen::Vector2d>& plate = std::nullopt);

} // namespace accrete::core
