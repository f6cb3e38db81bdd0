#pragma once

// Plain-type entry points to CGAL's geodesic distances on a surface (Surface_mesh_shortest_path
// and the heat method) for the tool-paths of §5.1; the CGAL headers stay in geodesic.cpp.

#include "accrete/core/mesh.h"

#include <vector>

namespace accrete::core::cgal {

// The distance along `surface` from each of its vertices to its boundary. The boundary, a set
// of polylines in the paper's terms, is approximated by point sources every `spacing` mm along
// each boundary edge (its vertices included). exact: Surface_mesh_shortest_path (Chen and Han's
// exact polyhedral distances); otherwise the heat method (Crane et al. 2013) on the mesh as it is
// (the intrinsic Delaunay variant loops forever on the layers' flat slivers), from the
// boundary vertices. Faces that would make the surface
// non-manifold are left out; their vertices get infinity when nothing else reaches them.
// Where the heat method's factorization fails, the exact distances are returned and
// *fellBack is set.
std::vector<double> distancesFromBoundary(const TriangleMesh& surface, double spacing, bool exact,
                                          bool* fellBack = nullptr);

} // namespace accrete::core::cgal
