#include "accrete/core/decomposition.h"

#include <algorithm>
#include <array>

#include "accrete/core/resources.h"

namespace accrete::core {

std::vector<Eigen::Vector3i> supportCells(const VoxelGrid& grid, const GrowingField& growing,
                                          const Platform* platform, int64_t* offPlate) {
  std::vector<Eigen::Vector3i> cells;
  std::vector<uint8_t> taken(size_t(grid.cellCount()), 0);
  std::vector<Eigen::Vector3i> column;
  for (int32_t v = 0; v < int32_t(grid.size()); ++v) {
    if (growing.layer[size_t(v)] != 0)
      continue;
    const Eigen::Vector3i& c = grid.voxels[v];
    column.clear();
    bool floor = true; // reaches the floor rather than printed material or another column
    for (int k = c.z() - 1; k >= 0 && floor; --k) {
      const Eigen::Vector3i below(c.x(), c.y(), k);
      const int32_t u = grid.voxelAt(below);
      if (u >= 0) {
        if (growing.layer[size_t(u)] != 0)
          floor = false; // rests on printed material
        continue;        // a missed voxel: it gets its own column
      }
      if (taken[size_t(grid.linearIndex(below))])
        floor = false; // the column below is already supported
      else
        column.push_back(below);
    }
    if (column.empty())
      continue;
    if (floor && platform && !platform->automatic &&
        !platform->contains(grid.cellCenter(column.back()).head<2>())) {
      if (offPlate)
        ++*offPlate;
      continue;
    }
    for (const Eigen::Vector3i& b : column) {
      taken[size_t(grid.linearIndex(b))] = 1;
      cells.push_back(b);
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
void support(Decomposition& d, const DecomposeOptions& options, Progress* progress) {
  d.missedBeforeSupport = d.growing.missed;
  if (!options.supportMissed)
    return;
  while (d.growing.missed > 0 && d.supportRounds < options.supportRounds) {
    d.supportColumnsOffPlate = 0; // of the last round: the ones still missing
    const std::vector<Eigen::Vector3i> cells =
        supportCells(d.grid, d.growing, &d.platform, &d.supportColumnsOffPlate);
    if (cells.empty())
      break;
    // A column standing on the floor beside an automatic plate widens the plate: its foot is
    // part of the first layer's footprint, and the front C(V u T) is grown again from it.
    if (d.platform.automatic) {
      std::vector<Eigen::Vector2d> feet;
      for (const Eigen::Vector3i& c : cells)
        if (c.z() == 0) { // the foot's four corners, where one is off the plate
          const Eigen::Vector2d p = d.grid.cellCenter(c).head<2>();
          const double r = 0.5 * d.grid.width;
          const std::array<Eigen::Vector2d, 4> corners = {
              p + Eigen::Vector2d(-r, -r), p + Eigen::Vector2d(r, -r), p + Eigen::Vector2d(r, r),
              p + Eigen::Vector2d(-r, r)};
          if (std::any_of(corners.begin(), corners.end(),
                          [&](const Eigen::Vector2d& q) { return !d.platform.contains(q); }))
            feet.insert(feet.end(), corners.begin(), corners.end());
        }
      if (!feet.empty())
        d.platform = widenedPlatform(d.platform, feet);
    }
    d.grid = d.grid.withCells(cells, VoxelGrid::Support);
    d.supportVoxels += int64_t(cells.size());
    ++d.supportRounds;
    peel(d, d.platform, options, progress);
    grow(d, d.platform, options, progress);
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
  d.platform = platform;
  grow(d, platform, options, progress);
  support(d, options, progress);
  d.secondsTotal = clock.seconds() + peeling.seconds;
  return d;
}

} // namespace accrete::core
