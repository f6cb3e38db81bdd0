#include "geodesic.h"
#include "library_guard.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Heat_method_3/Surface_mesh_geodesic_distances_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_shortest_path.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace accrete::core::cgal {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Vertex = Mesh::Vertex_index;
using ShortestPathTraits = CGAL::Surface_mesh_shortest_path_traits<Kernel, Mesh>;
using ShortestPath = CGAL::Surface_mesh_shortest_path<ShortestPathTraits>;

std::vector<double> distancesFromBoundary(const TriangleMesh& surface, double spacing, bool exact,
                                          bool* fellBack) {
  return guarded("compute geodesic distances on a layer", [&]() -> std::vector<double> {
    std::vector<double> out(surface.vertices.size(), std::numeric_limits<double>::infinity());
    // Faces that keep the surface a manifold (add_face refuses the others), then the mesh of
    // those alone: isolated vertices break the shortest-path sequence tree (CGAL issue 5280).
    std::vector<uint8_t> keep(surface.triangles.size(), 0);
    {
      Mesh trial;
      std::vector<Vertex> all;
      for (const Eigen::Vector3d& v : surface.vertices)
        all.push_back(trial.add_vertex(Point(v.x(), v.y(), v.z())));
      for (size_t t = 0; t < surface.triangles.size(); ++t) {
        const auto& f = surface.triangles[t];
        keep[t] = trial.add_face(all[size_t(f[0])], all[size_t(f[1])], all[size_t(f[2])]) !=
                  Mesh::null_face();
      }
    }
    Mesh mesh;
    std::vector<Vertex> vertices(surface.vertices.size(), Mesh::null_vertex());
    for (size_t t = 0; t < surface.triangles.size(); ++t)
      if (keep[t])
        for (int32_t v : surface.triangles[t])
          if (vertices[size_t(v)] == Mesh::null_vertex()) {
            const Eigen::Vector3d& p = surface.vertices[size_t(v)];
            vertices[size_t(v)] = mesh.add_vertex(Point(p.x(), p.y(), p.z()));
          }
    for (size_t t = 0; t < surface.triangles.size(); ++t)
      if (keep[t]) {
        const auto& f = surface.triangles[t];
        mesh.add_face(vertices[size_t(f[0])], vertices[size_t(f[1])], vertices[size_t(f[2])]);
      }
    if (mesh.number_of_faces() == 0)
      return out;

    std::vector<Vertex> boundary;
    for (Vertex v : mesh.vertices())
      if (mesh.is_border(v, false))
        boundary.push_back(v);
    if (boundary.empty())
      return out; // a closed surface has no boundary to measure from

    auto exactDistances = [&] {
      ShortestPath paths(mesh);
      for (Vertex v : boundary)
        paths.add_source_point(v);
      std::vector<ShortestPath::Face_location> sources;
      for (auto h : mesh.halfedges()) {
        if (!mesh.is_border(mesh.opposite(h)))
          continue;
        // h runs along the boundary inside its face: points every `spacing` between its ends.
        const Point& a = mesh.point(mesh.source(h));
        const Point& b = mesh.point(mesh.target(h));
        const int pieces = int(std::ceil(std::sqrt(CGAL::squared_distance(a, b)) / spacing));
        for (int i = 1; i < pieces; ++i)
          sources.push_back(paths.face_location(h, double(i) / double(pieces)));
      }
      paths.add_source_points(sources.begin(), sources.end());
      paths.build_sequence_tree();
      for (size_t n = 0; n < vertices.size(); ++n)
        if (vertices[n] != Mesh::null_vertex())
          out[n] = paths.shortest_distance_to_source_points(vertices[n]).first;
      return out;
    };
    if (exact)
      return exactDistances();

    try {
      auto distance = mesh.add_property_map<Vertex, double>("v:distance", 0.0).first;
      CGAL::Heat_method_3::Surface_mesh_geodesic_distances_3<Mesh, CGAL::Heat_method_3::Direct>
          heat(mesh);
      heat.add_sources(boundary);
      heat.estimate_geodesic_distances(distance);
      for (size_t n = 0; n < vertices.size(); ++n)
        if (vertices[n] != Mesh::null_vertex())
          out[n] = distance[vertices[n]];
    } catch (const CGAL::Failure_exception&) {
      // The heat method's factorization fails on some slivers: those get exact distances.
      if (fellBack)
        *fellBack = true;
      return exactDistances();
    }
    return out;
  });
}

} // namespace accrete::core::cgal
