#pragma once

#include "accrete/core/mesh.h"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace accrete::core {

struct PlatformOptions {
  // Width x depth of a rectangular plate centred under the model; empty: automatic.
  std::optional<Eigen::Vector2d> size;
  // Margin around the contact footprint of an automatic plate; negative: one voxel width.
  double margin = -1.0;
  // Plate thickness, drawn below z = 0.
  double thickness = 2.0;
};

// The finite printing platform T (§4.2). The convex front is C(V u T); a plate that reaches
// under an overhang would put the overhang inside the front before it is printed, so the
// automatic plate is only the convex hull of the first layer's footprint plus a margin.
struct Platform {
  // Convex polygon on z = 0, counter-clockwise seen from above, no repeated vertex.
  std::vector<Eigen::Vector2d> outline;
  double thickness = 2.0;
  bool automatic = true;
  double margin = 0.0;

  double area() const;
};

// Computes the plate for a placed mesh (lowest point at z = 0). contactHeight is the height of
// the first layer (one voxel width): the footprint is the solid's section with 0 <= z <= it.
Platform computePlatform(const TriangleMesh& placed, double contactHeight,
                         const PlatformOptions& options = {});

} // namespace accrete::core
