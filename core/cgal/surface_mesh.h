#pragma once

// The CGAL mesh type the Polygon Mesh Processing entry points share, and its conversions from
// core's plain triangle mesh. Included by the .cpp files of this folder only.

#include "accrete/core/mesh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <array>
#include <vector>

namespace accrete::core::cgal {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Face = Mesh::Face_index;

// The mesh's vertices added to `out`, in their order.
inline std::vector<Mesh::Vertex_index> addVertices(Mesh& out, const TriangleMesh& in) {
  std::vector<Mesh::Vertex_index> vertices;
  vertices.reserve(in.vertices.size());
  for (const Eigen::Vector3d& v : in.vertices)
    vertices.push_back(out.add_vertex(Point(v.x(), v.y(), v.z())));
  return vertices;
}

// The triangles as a mesh; false when one of them cannot join the others (not a manifold).
inline bool toMesh(const TriangleMesh& in, Mesh& m) {
  const std::vector<Mesh::Vertex_index> vertices = addVertices(m, in);
  for (const auto& t : in.triangles)
    if (m.add_face(vertices[size_t(t[0])], vertices[size_t(t[1])], vertices[size_t(t[2])]) ==
        Mesh::null_face())
      return false;
  return true;
}

inline std::array<Point, 3> cornersOf(const Mesh& m, Face f) {
  std::array<Point, 3> p;
  int n = 0;
  for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m))
    p[size_t(n++)] = m.point(v);
  return p;
}

} // namespace accrete::core::cgal
