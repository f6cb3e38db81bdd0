#pragma once

#include "accrete/core/mesh.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace accrete::core {

// The cells of a uniform grid around a closed mesh, each near its surface (a triangle meets it)
// or wholly inside or outside it. A working surface is trimmed by exact
// corefinement (Fig. 7) only where it comes near the model's surface: a triangle whose bounding
// box meets no near cell cannot cross the model, and lies on the side of its cells.
class ModelCells {
public:
  enum Side : uint8_t { Outside = 0, Near = 1, Inside = 2 };

  // `cell`: the cells' width, mm (a voxel's: the surfaces' triangles span a cell or two).
  ModelCells(const TriangleMesh& model, double cell);

  // The side of the cell holding p; Outside beyond the grid.
  Side side(const Eigen::Vector3d& p) const;
  // Near when the triangle's bounding box meets a near cell, else its cells' side.
  Side side(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) const;

private:
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return ((p - origin_) / cell_).array().floor().cast<int>();
  }
  Side at(const Eigen::Vector3i& c) const;

  double cell_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<uint8_t> side_;
};

} // namespace accrete::core
