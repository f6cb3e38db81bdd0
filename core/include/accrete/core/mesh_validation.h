#pragma once

#include "accrete/core/mesh.h"

#include <cstdint>
#include <string>

namespace accrete::core {

// Topological and geometric diagnosis of a triangle mesh.
struct MeshCheck {
  int64_t nonFiniteVertices = 0;
  int64_t boundaryEdges = 0;    // edges with one triangle
  int64_t nonManifoldEdges = 0; // edges with more than two triangles
  int64_t misorientedEdges = 0; // two-triangle edges used twice in the same direction
  int64_t components = 0;       // edge-connected triangle components
  double volume = 0.0;          // signed, mm^3

  bool closed() const { return boundaryEdges == 0; }
  bool edgeManifold() const { return nonManifoldEdges == 0; }
  bool consistentlyOriented() const { return misorientedEdges == 0; }
};

MeshCheck checkMesh(const TriangleMesh& mesh);

struct OrientResult {
  int64_t components = 0;
  int64_t flippedComponents = 0; // inside-out shells turned outward
  double volume = 0.0;           // after orientation, positive
};

// Requires a solid: finite coordinates, closed, edge-manifold, consistently oriented and of
// non-zero volume; throws Error (naming `file`) for the first requirement that fails. A shell
// whose volume is negative and which no other shell encloses is inside out: it is flipped.
// A negative shell inside another is a cavity and is kept.
OrientResult validateSolid(TriangleMesh& mesh, const std::string& file);

} // namespace accrete::core
