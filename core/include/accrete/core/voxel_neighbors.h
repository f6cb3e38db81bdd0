#pragma once

#include "accrete/core/voxel_grid.h"

#include <array>
#include <cstdint>

namespace accrete::core {

// Definition 1: the AM-stable neighbours (ASN) of a voxel are those at L1 distance 1 or 2, the
// 6 face and 12 edge neighbours. A vertex contact is too small an interface to build on.
inline constexpr std::array<std::array<int, 3>, 18> kStableNeighbors = {{
    {1, 0, 0},
    {-1, 0, 0},
    {0, 1, 0},
    {0, -1, 0},
    {0, 0, 1},
    {0, 0, -1},
    {1, 1, 0},
    {1, -1, 0},
    {-1, 1, 0},
    {-1, -1, 0},
    {1, 0, 1},
    {1, 0, -1},
    {-1, 0, 1},
    {-1, 0, -1},
    {0, 1, 1},
    {0, 1, -1},
    {0, -1, 1},
    {0, -1, -1},
}};

// Calls f(neighbour) for every AM-stable neighbour of `voxel` that is a voxel of the grid.
template <class F>
void forEachStableNeighbor(const VoxelGrid& grid, int32_t voxel, F&& f) {
  const Eigen::Vector3i& c = grid.voxels[voxel];
  for (const auto& d : kStableNeighbors) {
    const int32_t n = grid.voxelAt({c.x() + d[0], c.y() + d[1], c.z() + d[2]});
    if (n >= 0)
      f(n);
  }
}

} // namespace accrete::core
