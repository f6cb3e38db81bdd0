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
  Eigen::Vector2d centre() const; // the mean of the outline's vertices
  // Whether (x, y) lies on the plate's outline or inside it.
  bool contains(const Eigen::Vector2d& p) const;
};

// Computes the plate for a placed mesh (lowest point at z = 0). contactHeight is the height of
// the first layer (one voxel width): the footprint is the solid's section with 0 <= z <= it.
Platform computePlatform(const TriangleMesh& placed, double contactHeight,
                         const PlatformOptions& options = {});

// An automatic plate widened to reach under `footprint` too (points on z = 0, with the same
// margin): support columns that stand on the plate are part of the first layer's footprint.
Platform widenedPlatform(const Platform& platform, const std::vector<Eigen::Vector2d>& footprint);

} // namespace accrete::core
