#pragma once

#include "accrete/core/mesh.h"

#include <cstdint>
#include <string>

namespace accrete::core {

class Progress;

struct RepairOptions {
  int maxHoleEdges = 64; // holes with more border edges are left open (--repair-holes)
};

// What --repair did to a mesh; all zero (and `needed` false) when it was a valid solid already.
struct MeshRepair {
  bool requested = false;
  bool needed = false;
  int64_t nonFiniteFaces = 0;
  int64_t mergedVertices = 0;
  int64_t duplicateFaces = 0;
  int64_t degenerateFaces = 0;
  int64_t splitVertices = 0;
  int64_t turnedFaces = 0;
  int64_t looseFaces = 0;
  int64_t holesFilled = 0;
  int64_t holeFaces = 0;
  int64_t holesLeft = 0;
  int64_t largestHoleLeft = 0;
  int64_t shellsUnited = 0;
  int64_t foldsRemoved = 0;
  bool selfIntersectionsLeft = false;

  // "filled 1 hole (4 faces), removed 2 duplicate faces", or "nothing to repair".
  std::string summary() const;
};

// Repairs what keeps a mesh from being a solid, in the order that lets each step work: faces
// over non-finite vertices dropped, duplicate vertices merged, degenerate and duplicate faces
// removed, non-manifold vertices and edges split, faces turned to agree with their neighbours,
// loose open pieces removed, holes of at most `maxHoleEdges` edges filled and faired,
// overlapping shells united and shells crossing themselves mended (CGAL's Polygon Mesh Processing).
// A mesh that is a valid solid already (closed, edge-manifold, consistently oriented, not crossing
// itself) is left exactly as it is. Orientation outward is validateSolid's, after it.
// CGAL works in a child process (a crash there is a LibraryError); a cancel through `progress`
// stops it.
MeshRepair repairMesh(TriangleMesh& mesh, const RepairOptions& options = {},
                      Progress* progress = nullptr);

} // namespace accrete::core
