#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace accrete::core {

// The voxel representation H~ of the solid (§4.1): cubes of width w on a regular grid whose
// bottom face lies on the platform (z = 0). Cell (i, j, k) spans
// origin + w * [i, i+1] x [j, j+1] x [k, k+1].
struct VoxelGrid {
  // Per-voxel flags.
  enum Flag : uint8_t {
    Boundary = 1, // the cube meets the model's surface
    Interior = 2, // the cube's centre is inside the model
    Support = 4,  // not part of the model: added to hold up voxels that would be missed
  };

  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double width = 0.0;
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();

  // Cells of the voxels, in increasing linear cell index (k-major): bottom slab first.
  std::vector<Eigen::Vector3i> voxels;
  std::vector<uint8_t> flags; // one per voxel, Flag bits
  // Linear cell index -> voxel index, or -1 for an empty cell. Size dims.prod().
  std::vector<int32_t> cellToVoxel;

  int64_t size() const { return static_cast<int64_t>(voxels.size()); }
  int64_t cellCount() const { return int64_t(dims.x()) * dims.y() * dims.z(); }
  bool contains(const Eigen::Vector3i& c) const {
    return (c.array() >= 0).all() && (c.array() < dims.array()).all();
  }
  int64_t linearIndex(const Eigen::Vector3i& c) const {
    return c.x() + int64_t(dims.x()) * (c.y() + int64_t(dims.y()) * c.z());
  }
  // Voxel at cell c, or -1 when c is empty or outside the grid.
  int32_t voxelAt(const Eigen::Vector3i& c) const {
    return contains(c) ? cellToVoxel[linearIndex(c)] : -1;
  }
  Eigen::Vector3d cellCenter(const Eigen::Vector3i& c) const {
    return origin + width * (c.cast<double>().array() + 0.5).matrix();
  }
  Eigen::Vector3d center(int32_t voxel) const { return cellCenter(voxels[voxel]); }
  // The cell a point lies in (possibly outside the grid).
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return ((p - origin) / width).array().floor().cast<int>().matrix();
  }

  // A grid with the same cells plus `added` (empty cells of this grid), given `flags`; voxels
  // stay in cell order, so indices shift. oldToNew maps this grid's voxels into the result.
  VoxelGrid withCells(const std::vector<Eigen::Vector3i>& added, uint8_t flags,
                      std::vector<int32_t>* oldToNew = nullptr) const;
};

} // namespace accrete::core
