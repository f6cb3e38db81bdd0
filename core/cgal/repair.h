#pragma once

// Plain-type entry points to CGAL's Polygon Mesh Processing repairs (polygon soups, borders,
// hole filling, corefinement, self-intersection removal); the headers stay in repair.cpp.

#include "accrete/core/mesh.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace accrete::core::cgal {

struct SurfaceRepair {
  int64_t nonFiniteFaces = 0;  // faces over a vertex with a non-finite coordinate, dropped
  int64_t mergedVertices = 0;  // vertices at the same position as another, made one
  int64_t duplicateFaces = 0;  // faces over the same three vertices as another (all removed)
  int64_t degenerateFaces = 0; // faces of no area, collapsed
  int64_t splitVertices = 0;   // copies made of vertices and edges where the surface is no manifold
  int64_t turnedFaces = 0;     // faces turned to agree with their neighbours' orientation
  int64_t looseFaces = 0;      // of open components too small to be part of the solid, removed
  int64_t holesFilled = 0;     // border cycles of at most maxHoleEdges edges, filled and faired
  int64_t holeFaces = 0;       // faces they added
  int64_t holesLeft = 0;       // border cycles longer than maxHoleEdges, left open
  int64_t largestHoleLeft = 0; // edges of the longest of those
};

// The surface made a valid, consistently oriented polygon mesh (PMP::repair_polygon_soup,
// orient_polygon_soup, remove_degenerate_faces), rid of loose open pieces whose
// area is under 1 % of the whole, with its holes of at most `maxHoleEdges` edges filled
// (PMP::triangulate_refine_and_fair_hole). Faces over non-finite vertices are dropped first.
TriangleMesh repairSurface(const TriangleMesh& mesh, int maxHoleEdges, SurfaceRepair& counts);

struct IntersectionRepair {
  int64_t shellsUnited = 0; // closed shells overlapping another, joined by their union
  int64_t foldsRemoved = 0; // shells crossing themselves, mended where they cross
  bool clean = false;       // no crossing is left
};

// A closed mesh whose shells overlap one another is replaced by their union (PMP's
// corefinement); a shell that crosses itself is mended locally
// (PMP::experimental::remove_self_intersections). `crossings` are the mesh's crossing triangle
// pairs (trim.h's selfIntersections), which the caller has found already. `clean` says whether
// it worked.
TriangleMesh removeSelfIntersections(const TriangleMesh& mesh,
                                     const std::vector<std::pair<int32_t, int32_t>>& crossings,
                                     IntersectionRepair& counts);

} // namespace accrete::core::cgal
