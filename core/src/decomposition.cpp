#include "accrete/core/decomposition.h"

#include "accrete/core/resources.h"

namespace accrete::core {

std::vector<Eigen::Vector3i> supportCells(const VoxelGrid& grid, const GrowingField& growing) {
  std::vector<Eigen::Vector3i> cells;
  std::vector<uint8_t> taken(size_t(grid.cellCount()), 0);
  for (int32_t v = 0; v < int32_t(grid.size()); ++v) {
    if (growing.layer[size_t(v)] != 0)
      continue;
    const Eigen::Vector3i& c = grid.voxels[v];
    for (int k = c.z() - 1; k >= 0; --k) {
      const Eigen::Vector3i below(c.x(), c.y(), k);
      const int32_t u = grid.voxelAt(below);
      if (u >= 0) {
        if (growing.layer[size_t(u)] != 0)
          break;  // rests on printed material
        continue; // a missed voxel: it gets its own column
      }
      const int64_t cell = grid.linearIndex(below);
      if (taken[size_t(cell)])
        break; // the column below is already supported
      taken[size_t(cell)] = 1;
      cells.push_back(below);
    }
  }
  return cells;
}

namespace {

void grow(Decomposition& d, const Platform& platform, const DecomposeOptions& options,
          Progress* progress) {
  d.growing = computeGrowingField(d.grid, platform, &d.peeling, options.grow, progress);
  d.secondsGrowing += d.growing.secondsGrowing;
  d.secondsShadow += d.growing.secondsShadow;
}

void peel(Decomposition& d, const Platform& platform, const DecomposeOptions& options,
          Progress* progress) {
  d.peeling = computePeelingField(d.grid, platform, options.peel, progress);
  d.secondsPeeling += d.peeling.seconds;
}

// Adds supports and grows again while voxels are missed.
void support(Decomposition& d, const Platform& platform, const DecomposeOptions& options,
             Progress* progress) {
  d.missedBeforeSupport = d.growing.missed;
  if (!options.supportMissed)
    return;
  while (d.growing.missed > 0 && d.supportRounds < options.supportRounds) {
    const std::vector<Eigen::Vector3i> cells = supportCells(d.grid, d.growing);
    if (cells.empty())
      break;
    d.grid = d.grid.withCells(cells, VoxelGrid::Support);
    d.supportVoxels += int64_t(cells.size());
    ++d.supportRounds;
    peel(d, platform, options, progress);
    grow(d, platform, options, progress);
  }
}

} // namespace

Decomposition computeDecomposition(const VoxelGrid& grid, const Platform& platform,
                                   const PeelingField& peeling, const DecomposeOptions& options,
                                   Progress* progress) {
  Stopwatch clock;
  Decomposition d;
  d.grid = grid;
  d.peeling = peeling;
  d.secondsPeeling = peeling.seconds;
  grow(d, platform, options, progress);
  support(d, platform, options, progress);
  d.secondsTotal = clock.seconds() + peeling.seconds;
  return d;
}

} // namespace accrete::core
