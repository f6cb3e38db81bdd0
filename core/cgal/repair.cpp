#include "repair.h"
#include "library_guard.h"
#include "surface_mesh.h"
#include "trim.h"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace accrete::core::cgal {

using Halfedge = Mesh::Halfedge_index;

namespace {

TriangleMesh toTriangles(Mesh& m) {
  m.collect_garbage();
  TriangleMesh out;
  out.vertices.reserve(m.number_of_vertices());
  for (Mesh::Vertex_index v : m.vertices()) {
    const Point& p = m.point(v);
    out.vertices.emplace_back(p.x(), p.y(), p.z());
  }
  out.triangles.reserve(m.number_of_faces());
  for (Face f : m.faces()) {
    std::array<int32_t, 3> t{};
    int n = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(m.halfedge(f), m))
      if (n < 3)
        t[size_t(n++)] = int32_t(v.idx());
    if (n == 3)
      out.triangles.push_back(t);
  }
  return out;
}

// The triangles listed, with only the vertices they use.
TriangleMesh subset(const TriangleMesh& mesh, const std::vector<int32_t>& triangles) {
  TriangleMesh out;
  std::map<int32_t, int32_t> index;
  for (int32_t t : triangles) {
    std::array<int32_t, 3> f{};
    for (int c = 0; c < 3; ++c) {
      const int32_t v = mesh.triangles[size_t(t)][size_t(c)];
      const auto [it, added] = index.try_emplace(v, int32_t(out.vertices.size()));
      if (added)
        out.vertices.push_back(mesh.vertices[size_t(v)]);
      f[size_t(c)] = it->second;
    }
    out.triangles.push_back(f);
  }
  return out;
}

void appendTo(TriangleMesh& out, const TriangleMesh& in) {
  const int32_t offset = int32_t(out.vertices.size());
  out.vertices.insert(out.vertices.end(), in.vertices.begin(), in.vertices.end());
  for (const auto& t : in.triangles)
    out.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

// Edge-connected components of the triangles (by vertex index), numbered by first triangle.
std::vector<int32_t> componentsOf(const TriangleMesh& mesh, int32_t& count) {
  std::vector<int32_t> parent(mesh.triangles.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int32_t x) {
    while (parent[size_t(x)] != x)
      x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
    return x;
  };
  std::map<std::pair<int32_t, int32_t>, int32_t> firstUse;
  for (int32_t t = 0; t < int32_t(mesh.triangles.size()); ++t)
    for (int c = 0; c < 3; ++c) {
      const int32_t a = mesh.triangles[size_t(t)][size_t(c)];
      const int32_t b = mesh.triangles[size_t(t)][size_t((c + 1) % 3)];
      const auto [it, added] = firstUse.try_emplace({std::min(a, b), std::max(a, b)}, t);
      if (!added) {
        const int32_t x = find(it->second), y = find(t);
        parent[size_t(std::max(x, y))] = std::min(x, y);
      }
    }
  std::vector<int32_t> label(mesh.triangles.size(), -1), component(mesh.triangles.size());
  count = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int32_t root = find(int32_t(t));
    if (label[size_t(root)] < 0)
      label[size_t(root)] = count++;
    component[t] = label[size_t(root)];
  }
  return component;
}

// Pieces of the soup that hang on the rest by edges of three or more faces, or by nothing, and
// are open and small (under 1 % of the area): a fin standing on the surface, a stray sheet. The
// pieces are what the faces make joined across the edges of exactly two; a box welded to another
// along an edge is a closed piece and stays. The faces removed are counted.
int64_t removeLoosePieces(const std::vector<Point>& points,
                          std::vector<std::vector<std::size_t>>& polygons) {
  std::map<std::pair<size_t, size_t>, std::vector<size_t>> facesOf;
  for (size_t f = 0; f < polygons.size(); ++f)
    for (size_t c = 0; c < 3; ++c) {
      const size_t a = polygons[f][c], b = polygons[f][(c + 1) % 3];
      facesOf[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  std::vector<size_t> parent(polygons.size());
  std::iota(parent.begin(), parent.end(), size_t(0));
  auto find = [&](size_t x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [edge, faces] : facesOf)
    if (faces.size() == 2) {
      const size_t x = find(faces[0]), y = find(faces[1]);
      parent[std::max(x, y)] = std::min(x, y);
    }
  std::vector<double> area(polygons.size(), 0.0);
  std::vector<uint8_t> open(polygons.size(), 0);
  double total = 0.0;
  for (size_t f = 0; f < polygons.size(); ++f) {
    const double a = std::sqrt(
        CGAL::squared_area(points[polygons[f][0]], points[polygons[f][1]], points[polygons[f][2]]));
    area[find(f)] += a;
    total += a;
  }
  for (const auto& [edge, faces] : facesOf)
    if (faces.size() != 2)
      for (size_t f : faces)
        open[find(f)] = 1;
  const size_t before = polygons.size();
  size_t kept = 0;
  for (size_t f = 0; f < polygons.size(); ++f) {
    const size_t piece = find(f);
    if (open[piece] && area[piece] < 0.01 * total)
      continue;
    polygons[kept++] = polygons[f];
  }
  polygons.resize(kept);
  return int64_t(before - kept);
}

} // namespace

TriangleMesh repairSurface(const TriangleMesh& mesh, int maxHoleEdges, SurfaceRepair& counts) {
  return guarded("repair the mesh", [&]() -> TriangleMesh {
    std::vector<Point> points;
    points.reserve(mesh.vertices.size());
    for (const Eigen::Vector3d& v : mesh.vertices)
      points.emplace_back(v.x(), v.y(), v.z());
    std::vector<std::vector<std::size_t>> polygons;
    polygons.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
      if (!mesh.vertices[size_t(t[0])].allFinite() || !mesh.vertices[size_t(t[1])].allFinite() ||
          !mesh.vertices[size_t(t[2])].allFinite()) {
        ++counts.nonFiniteFaces;
        continue;
      }
      polygons.push_back({size_t(t[0]), size_t(t[1]), size_t(t[2])});
    }
    for (Point& p : points) // left unused by every face now; removed with the isolated points
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
        p = Point(0, 0, 0);

    counts.mergedVertices = int64_t(PMP::merge_duplicate_points_in_polygon_soup(points, polygons));
    // A face over a vertex twice, once its vertices are merged, has no area: it goes.
    const size_t faces = polygons.size();
    polygons.erase(std::remove_if(polygons.begin(), polygons.end(),
                                  [](const std::vector<std::size_t>& p) {
                                    return p[0] == p[1] || p[1] == p[2] || p[2] == p[0];
                                  }),
                   polygons.end());
    counts.degenerateFaces += int64_t(faces - polygons.size());
    // Two faces over the same vertices are a face given twice or two shells welded along it, facing
    // each other: neither bounds the solid. A face given twice leaves a hole, filled below.
    counts.duplicateFaces = int64_t(PMP::merge_duplicate_polygons_in_polygon_soup(
        points, polygons,
        PMP::parameters::erase_all_duplicates(true).require_same_orientation(false)));
    counts.looseFaces += removeLoosePieces(points, polygons);
    PMP::remove_isolated_points_in_polygon_soup(points, polygons);
    const size_t before = points.size();
    const std::vector<std::vector<std::size_t>> unoriented = polygons;
    PMP::orient_polygon_soup(points, polygons);
    counts.splitVertices = int64_t(points.size() - before);
    // A face turned has its corners, by position, in the other cyclic order.
    for (size_t i = 0; i < polygons.size(); ++i) {
      const auto& was = unoriented[i];
      const auto& is = polygons[i];
      for (int k = 0; k < 3; ++k)
        if (points[was[0]] == points[is[size_t(k)]]) {
          if (points[was[1]] != points[is[size_t((k + 1) % 3)]])
            ++counts.turnedFaces;
          break;
        }
    }

    Mesh m;
    PMP::polygon_soup_to_polygon_mesh(points, polygons, m);
    std::vector<Face> degenerate;
    PMP::degenerate_faces(m, std::back_inserter(degenerate));
    if (!degenerate.empty()) {
      counts.degenerateFaces += int64_t(degenerate.size());
      PMP::remove_degenerate_faces(m);
      m.collect_garbage();
    }
    counts.splitVertices += int64_t(PMP::duplicate_non_manifold_vertices(m));

    // Loose open pieces (a fin on an edge of three faces, a stray sheet) are no part of the solid.
    auto component = m.add_property_map<Face, std::size_t>("f:component", 0).first;
    const std::size_t components = PMP::connected_components(m, component);
    std::vector<double> area(components, 0.0);
    std::vector<uint8_t> open(components, 0);
    double total = 0.0;
    for (Face f : m.faces()) {
      const double a = PMP::face_area(f, m);
      area[component[f]] += a;
      total += a;
      for (Halfedge h : CGAL::halfedges_around_face(m.halfedge(f), m))
        if (m.is_border(m.opposite(h)))
          open[component[f]] = 1;
    }
    std::vector<std::size_t> loose;
    for (std::size_t c = 0; c < components; ++c)
      if (open[c] && area[c] < 0.01 * total)
        loose.push_back(c);
    if (!loose.empty()) {
      for (Face f : m.faces())
        if (std::binary_search(loose.begin(), loose.end(), component[f]))
          ++counts.looseFaces;
      PMP::remove_connected_components(m, loose, component);
      m.collect_garbage();
    }

    std::vector<Halfedge> cycles;
    PMP::extract_boundary_cycles(m, std::back_inserter(cycles));
    for (Halfedge h : cycles) {
      const int64_t edges = int64_t(CGAL::halfedges_around_face(h, m).size());
      if (edges > maxHoleEdges) {
        ++counts.holesLeft;
        counts.largestHoleLeft = std::max(counts.largestHoleLeft, edges);
        continue;
      }
      std::vector<Face> added;
      PMP::triangulate_refine_and_fair_hole(m, h, std::back_inserter(added),
                                            CGAL::Emptyset_iterator());
      ++counts.holesFilled;
      counts.holeFaces += int64_t(added.size());
    }
    return toTriangles(m);
  });
}

TriangleMesh removeSelfIntersections(const TriangleMesh& mesh,
                                     const std::vector<std::pair<int32_t, int32_t>>& crossings,
                                     IntersectionRepair& counts) {
  return guarded("remove the mesh's self-intersections", [&]() -> TriangleMesh {
    int32_t components = 0;
    const std::vector<int32_t> component = componentsOf(mesh, components);
    // Shells crossing one another are joined in groups; a shell crossing itself is mended.
    std::vector<int32_t> group(static_cast<size_t>(components));
    std::iota(group.begin(), group.end(), 0);
    auto find = [&](int32_t x) {
      while (group[size_t(x)] != x)
        x = group[size_t(x)] = group[size_t(group[size_t(x)])];
      return x;
    };
    std::vector<uint8_t> folded(static_cast<size_t>(components), 0);
    for (const auto& [a, b] : crossings) {
      const int32_t x = component[size_t(a)], y = component[size_t(b)];
      if (x == y) {
        folded[size_t(x)] = 1;
        continue;
      }
      const int32_t rx = find(x), ry = find(y);
      group[size_t(std::max(rx, ry))] = std::min(rx, ry);
    }
    std::vector<std::vector<int32_t>> trianglesOf(static_cast<size_t>(components));
    for (int32_t t = 0; t < int32_t(mesh.triangles.size()); ++t)
      trianglesOf[size_t(component[size_t(t)])].push_back(t);

    std::vector<TriangleMesh> shells(static_cast<size_t>(components));
    for (int32_t c = 0; c < components; ++c) {
      shells[size_t(c)] = subset(mesh, trianglesOf[size_t(c)]);
      if (!folded[size_t(c)])
        continue;
      Mesh m;
      if (!toMesh(shells[size_t(c)], m))
        continue;
      if (PMP::experimental::remove_self_intersections(m))
        ++counts.foldsRemoved;
      shells[size_t(c)] = toTriangles(m);
    }

    TriangleMesh out;
    std::map<int32_t, std::vector<int32_t>> members;
    for (int32_t c = 0; c < components; ++c)
      members[find(c)].push_back(c);
    for (const auto& [root, list] : members) {
      if (list.size() == 1) {
        appendTo(out, shells[size_t(root)]);
        continue;
      }
      // Corefinement needs each operand closed, free of self-intersections and degenerate
      // faces and bounding a volume, or it crashes. A union of crossing shells can itself have
      // faces over coincident vertices (found by fuzzing), so each result is held to the same
      // before the next shell joins it; a group that fails is left as it was.
      auto sound = [](const Mesh& m) {
        if (!CGAL::is_closed(m))
          return false;
        for (Mesh::Face_index f : m.faces())
          if (PMP::is_degenerate_triangle_face(f, m))
            return false;
        return !PMP::does_self_intersect(m) && PMP::does_bound_a_volume(m);
      };
      Mesh united;
      bool ok = toMesh(shells[size_t(list[0])], united) && sound(united);
      for (size_t i = 1; ok && i < list.size(); ++i) {
        Mesh next, result;
        ok = toMesh(shells[size_t(list[i])], next) && sound(next) &&
             PMP::corefine_and_compute_union(united, next, result) && sound(result);
        if (ok)
          united = std::move(result);
      }
      if (!ok) { // left as it was: the check after says it is not clean
        for (int32_t c : list)
          appendTo(out, shells[size_t(c)]);
        continue;
      }
      counts.shellsUnited += int64_t(list.size());
      appendTo(out, toTriangles(united));
    }
    counts.clean = selfIntersections(out).empty();
    return out;
  });
}

} // namespace accrete::core::cgal
