#include "accrete/core/voxel_grid.h"

#include "accrete/core/errors.h"

#include <algorithm>

namespace accrete::core {

VoxelGrid VoxelGrid::withCells(const std::vector<Eigen::Vector3i>& added, uint8_t addedFlags,
                               std::vector<int32_t>* oldToNew) const {
  std::vector<int64_t> cells;
  cells.reserve(added.size());
  for (const Eigen::Vector3i& c : added) {
    ACCRETE_ASSERT(contains(c) && voxelAt(c) < 0, "added cells are empty cells of the grid");
    cells.push_back(linearIndex(c));
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());

  VoxelGrid out;
  out.origin = origin;
  out.width = width;
  out.dims = dims;
  out.cellToVoxel.assign(cellToVoxel.size(), -1);
  out.voxels.reserve(voxels.size() + cells.size());
  out.flags.reserve(voxels.size() + cells.size());
  if (oldToNew)
    oldToNew->assign(voxels.size(), -1);
  size_t next = 0; // merge the two cell-ordered sequences
  auto push = [&](const Eigen::Vector3i& c, uint8_t f) {
    out.cellToVoxel[size_t(out.linearIndex(c))] = int32_t(out.voxels.size());
    out.voxels.push_back(c);
    out.flags.push_back(f);
  };
  auto addedCell = [&](int64_t cell) {
    const int64_t plane = int64_t(dims.x()) * dims.y();
    return Eigen::Vector3i(int(cell % dims.x()), int((cell / dims.x()) % dims.y()),
                           int(cell / plane));
  };
  for (size_t v = 0; v < voxels.size(); ++v) {
    const int64_t cell = linearIndex(voxels[v]);
    while (next < cells.size() && cells[next] < cell)
      push(addedCell(cells[next++]), addedFlags);
    if (oldToNew)
      (*oldToNew)[v] = int32_t(out.voxels.size());
    push(voxels[v], flags[v]);
  }
  while (next < cells.size())
    push(addedCell(cells[next++]), addedFlags);
  return out;
}

} // namespace accrete::core
