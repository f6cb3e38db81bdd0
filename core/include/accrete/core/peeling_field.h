#pragma once

#include "accrete/core/platform.h"
#include "accrete/core/progress.h"
#include "accrete/core/voxel_grid.h"

#include <cstdint>
#include <vector>

namespace accrete::core {

struct PeelingOptions {
  // Definition 3's eps for the peel: a voxel is peeled when it is not inside the hull of what
  // remains. Negative: half a voxel width, which peels sheets one voxel thick.
  double epsilon = -1.0;
  // Keep, of each sheet, the voxels without which what remains would come off the platform
  // in pieces (Fig. 6(a)), so that every F~ <= f region can be grown from the platform.
  bool keepGrounded = true;
};

// The peeling field of §4.4: sheets of one voxel peeled, one after the other, off the convex
// hull of the voxels that remain, as a 5-axis mill would remove material from a part held on
// the platform. The plate (top and bottom) is part of that hull, so that it shields the voxels
// it carries, which are removed last: its inverse F~ (eq. 1) then orders the growth from the
// platform outwards.
struct PeelingField {
  std::vector<int32_t> peel;    // F: 1 for the outermost sheet
  std::vector<int32_t> inverse; // F~ = 1 + max F - F: 1 for the innermost sheet
  int32_t sheets = 0;           // max F
  int64_t hulls = 0;            // convex hulls computed
  int64_t keptGrounded = 0;     // sheet voxels kept back to hold what remains together
  double seconds = 0.0;
};

PeelingField computePeelingField(const VoxelGrid& grid, const Platform& platform,
                                 const PeelingOptions& options = {}, Progress* progress = nullptr);

// The voxels whose centres can be vertices of their convex hull: the first and last voxel of
// `members` along every grid line in x, y and z. Any other voxel lies between two of these.
std::vector<int32_t> hullCandidates(const VoxelGrid& grid, const std::vector<int32_t>& members);

} // namespace accrete::core
