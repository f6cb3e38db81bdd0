#pragma once

#include "accrete/core/growing_field.h"
#include "accrete/core/peeling_field.h"
#include "accrete/core/platform.h"
#include "accrete/core/progress.h"
#include "accrete/core/voxel_grid.h"

#include <cstdint>

namespace accrete::core {

struct DecomposeOptions {
  GrowOptions grow;
  PeelingOptions peel;
  // Fig. 14c: add support voxels under the missed voxels and grow again, up to supportRounds
  // times, until nothing is missed.
  bool supportMissed = false;
  int supportRounds = 3;
};

// The curved-layer decomposition of §4 on one voxel grid: the peeling field F, its inverse F~
// and the growing field G, with the support voxels added to reach what would be missed.
struct Decomposition {
  VoxelGrid grid;       // the model's voxels, plus support voxels (flag Support) when added
  PeelingField peeling; // of `grid`
  GrowingField growing; // of `grid`
  // The plate T the layers grow from: the one given, widened (when automatic) to stand under
  // the support columns that reach the floor beside it. Support voxels never stand off it.
  Platform platform;
  int64_t supportVoxels = 0;
  int64_t supportColumnsOffPlate = 0; // columns a fixed plate does not reach: not added
  int supportRounds = 0;              // growths repeated with supports
  int64_t missedBeforeSupport = 0;
  double secondsPeeling = 0.0; // every peel, supports included
  double secondsGrowing = 0.0; // front advancing, shadow prevention excluded
  double secondsShadow = 0.0;
  double secondsTotal = 0.0;
};

// Grows G on `grid` governed by `peeling` (its peeling field, computed once per grid so that
// a change of the growth options alone, such as the GUI's delta-f slider, re-runs only this),
// then adds supports when asked.
Decomposition computeDecomposition(const VoxelGrid& grid, const Platform& platform,
                                   const PeelingField& peeling,
                                   const DecomposeOptions& options = {},
                                   Progress* progress = nullptr);

// Support columns for the voxels G left at 0: every empty cell straight below one of them,
// down to a printed voxel or to the floor. With a fixed plate (`platform` not automatic), a
// column whose foot would stand off it is left out and counted in `offPlate`.
std::vector<Eigen::Vector3i> supportCells(const VoxelGrid& grid, const GrowingField& growing,
                                          const Platform* platform = nullptr,
                                          int64_t* offPlate = nullptr);

} // namespace accrete::core
