#include "trim.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Surface_mesh.h>

#include <limits>

namespace accrete::core::cgal {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Face = Mesh::Face_index;

namespace {

void append(Mesh& out, const TriangleMesh& in, Mesh::Property_map<Face, int32_t>* tag,
            int32_t value) {
  std::vector<Mesh::Vertex_index> vertices;
  vertices.reserve(in.vertices.size());
  for (const Eigen::Vector3d& v : in.vertices)
    vertices.push_back(out.add_vertex(Point(v.x(), v.y(), v.z())));
  for (const auto& t : in.triangles) {
    const Face f =
        out.add_face(vertices[size_t(t[0])], vertices[size_t(t[1])], vertices[size_t(t[2])]);
    if (f != Mesh::null_face() && tag)
      (*tag)[f] = value;
  }
}

} // namespace

namespace {

// Keeps the surface a face came from when corefinement splits it.
struct KeepTag : public PMP::Corefinement::Default_visitor<Mesh> {
  Mesh::Property_map<Face, int32_t>* tag = nullptr;
  const Mesh* surfaces = nullptr;
  int32_t current = -1;
  void before_subface_creations(Face split, const Mesh& tm) {
    current = &tm == surfaces ? (*tag)[split] : -1;
  }
  void after_subface_created(Face created, const Mesh& tm) {
    if (&tm == surfaces)
      (*tag)[created] = current;
  }
};

} // namespace

std::vector<TriangleMesh> clipInside(const std::vector<TriangleMesh>& surfaces,
                                     const TriangleMesh& model) {
  std::vector<TriangleMesh> out(surfaces.size());
  Mesh clipper;
  append(clipper, model, nullptr, 0);
  // All surfaces in one corefinement (one tree of the model instead of one per surface): the
  // surfaces are disjoint valid meshes, and a tag per face says which each piece came from.
  Mesh all;
  auto tag = all.add_property_map<Face, int32_t>("f:surface", -1).first;
  for (size_t s = 0; s < surfaces.size(); ++s)
    append(all, surfaces[s], &tag, int32_t(s));
  if (all.number_of_faces() == 0)
    return out;
  KeepTag visitor;
  visitor.tag = &tag;
  visitor.surfaces = &all;
  PMP::clip(all, clipper, CGAL::parameters::clip_volume(false).visitor(visitor),
            CGAL::parameters::do_not_modify(true));
  // Pieces that corefinement retriangulated without naming a source take their neighbour's.
  std::vector<Face> queue;
  for (Face f : all.faces())
    if (tag[f] >= 0)
      queue.push_back(f);
  for (size_t q = 0; q < queue.size(); ++q)
    for (Mesh::Halfedge_index h : CGAL::halfedges_around_face(all.halfedge(queue[q]), all)) {
      const Face g = all.face(all.opposite(h));
      if (g != Mesh::null_face() && tag[g] < 0) {
        tag[g] = tag[queue[q]];
        queue.push_back(g);
      }
    }
  std::vector<int32_t> index(all.number_of_vertices() + all.number_of_removed_vertices(), -1);
  std::vector<int32_t> owner(index.size(), -1);
  for (Face f : all.faces()) {
    const int32_t s = tag[f];
    if (s < 0 || size_t(s) >= surfaces.size())
      continue;
    std::array<int32_t, 3> t{};
    int c = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(all.halfedge(f), all)) {
      if (c >= 3)
        break;
      if (owner[v.idx()] != s) { // a vertex belongs to one surface
        owner[v.idx()] = s;
        index[v.idx()] = int32_t(out[size_t(s)].vertices.size());
        const Point& p = all.point(v);
        out[size_t(s)].vertices.emplace_back(p.x(), p.y(), p.z());
      }
      t[size_t(c++)] = index[v.idx()];
    }
    if (c == 3)
      out[size_t(s)].triangles.push_back(t);
  }
  return out;
}

std::vector<double> distancesTo(const TriangleMesh& mesh,
                                const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> out(points.size(), std::numeric_limits<double>::infinity());
  if (mesh.triangles.empty())
    return out;
  Mesh m;
  append(m, mesh, nullptr, 0);
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
  Tree tree(faces(m).first, faces(m).second, m);
  tree.accelerate_distance_queries();
  for (size_t i = 0; i < points.size(); ++i)
    out[i] = std::sqrt(tree.squared_distance(Point(points[i].x(), points[i].y(), points[i].z())));
  return out;
}

bool meshesIntersect(const TriangleMesh& a, const TriangleMesh& b) {
  Mesh ma, mb;
  append(ma, a, nullptr, 0);
  append(mb, b, nullptr, 0);
  if (ma.number_of_faces() == 0 || mb.number_of_faces() == 0)
    return false;
  return PMP::do_intersect(ma, mb);
}

} // namespace accrete::core::cgal
