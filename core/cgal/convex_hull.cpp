#include "convex_hull.h"
#include "library_guard.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/convex_hull_3.h>

#include <iterator>

namespace accrete::core::cgal {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point3>;

std::vector<Eigen::Vector2d> convexHull2(const std::vector<Eigen::Vector2d>& points) {
  return guarded("compute a convex hull", [&]() -> std::vector<Eigen::Vector2d> {
    std::vector<Kernel::Point_2> in;
    in.reserve(points.size());
    for (const Eigen::Vector2d& p : points)
      in.emplace_back(p.x(), p.y());
    std::vector<Kernel::Point_2> hull;
    CGAL::convex_hull_2(in.begin(), in.end(), std::back_inserter(hull));
    std::vector<Eigen::Vector2d> out;
    out.reserve(hull.size());
    for (const Kernel::Point_2& p : hull)
      out.emplace_back(p.x(), p.y());
    return out;
  });
}

namespace {

// The dimension of the points' affine hull, with exact predicates.
int affineDimension(const std::vector<Point3>& p) {
  if (p.empty())
    return -1;
  size_t a = 0, b = 1;
  while (b < p.size() && p[b] == p[a])
    ++b;
  if (b == p.size())
    return 0;
  size_t c = b + 1;
  while (c < p.size() && CGAL::collinear(p[a], p[b], p[c]))
    ++c;
  if (c == p.size())
    return 1;
  for (size_t d = c + 1; d < p.size(); ++d)
    if (!CGAL::coplanar(p[a], p[b], p[c], p[d]))
      return 3;
  return 2;
}

// Vertices and fan-triangulated faces of a convex surface mesh (its faces are convex).
Polytope3 fromMesh(const Mesh& mesh) {
  Polytope3 out;
  out.dimension = 3;
  std::vector<int32_t> index(mesh.number_of_vertices() + mesh.number_of_removed_vertices(), -1);
  for (Mesh::Vertex_index v : mesh.vertices()) {
    const Point3& p = mesh.point(v);
    index[v.idx()] = static_cast<int32_t>(out.vertices.size());
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<int32_t> ring;
  for (Mesh::Face_index f : mesh.faces()) {
    ring.clear();
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      ring.push_back(index[v.idx()]);
    for (size_t i = 1; i + 1 < ring.size(); ++i)
      out.triangles.push_back({ring[0], ring[i], ring[i + 1]});
  }
  return out;
}

} // namespace

Polytope3 convexHull3(const std::vector<Eigen::Vector3d>& points) {
  return guarded("compute a convex hull", [&]() -> Polytope3 {
    std::vector<Point3> in;
    in.reserve(points.size());
    for (const Eigen::Vector3d& p : points)
      in.emplace_back(p.x(), p.y(), p.z());
    Polytope3 out;
    out.dimension = affineDimension(in);
    if (out.dimension < 3) {
      // No volume: keep the distinct input points as vertices, without faces.
      std::sort(in.begin(), in.end());
      in.erase(std::unique(in.begin(), in.end()), in.end());
      for (const Point3& p : in)
        out.vertices.emplace_back(p.x(), p.y(), p.z());
      return out;
    }
    Mesh mesh;
    CGAL::convex_hull_3(in.begin(), in.end(), mesh);
    return fromMesh(mesh);
  });
}

int orientation(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const Eigen::Vector3d& d) {
  return static_cast<int>(
      CGAL::orientation(Point3(a.x(), a.y(), a.z()), Point3(b.x(), b.y(), b.z()),
                        Point3(c.x(), c.y(), c.z()), Point3(d.x(), d.y(), d.z())));
}

} // namespace accrete::core::cgal
