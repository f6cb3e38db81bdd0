#include "trim.h"

#include "library_guard.h"
#include "surface_mesh.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Side_of_triangle_mesh.h>

#include <limits>
#include <optional>

namespace accrete::core::cgal {

namespace {

void append(Mesh& out, const TriangleMesh& in, Mesh::Property_map<Face, int32_t>* tag,
            int32_t value) {
  const std::vector<Mesh::Vertex_index> vertices = addVertices(out, in);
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

namespace {

// The faces of the corefined `all` in the surfaces their tags name, each surface's vertices
// numbered as its faces first use them; `side(f)` < 0 drops a face, else it is the face's flag.
template <class Side>
void extract(Mesh& all, Mesh::Property_map<Face, int32_t>& tag, std::vector<TriangleMesh>& out,
             std::vector<std::vector<uint8_t>>* flags, Side side) {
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
    if (s < 0 || size_t(s) >= out.size())
      continue;
    const int flag = side(f);
    if (flag < 0)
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
    if (c == 3) {
      out[size_t(s)].triangles.push_back(t);
      if (flags)
        (*flags)[size_t(s)].push_back(uint8_t(flag));
    }
  }
}

} // namespace

namespace {

// The model and all surfaces, ready for one corefinement (one tree of the model instead of one
// per surface): the surfaces are disjoint valid meshes, and a tag per face says which each
// piece came from.
struct Trimming {
  Mesh clipper, all;
  Mesh::Property_map<Face, int32_t> tag;
  KeepTag visitor;

  Trimming(const std::vector<TriangleMesh>& surfaces, const TriangleMesh& model) {
    append(clipper, model, nullptr, 0);
    tag = all.add_property_map<Face, int32_t>("f:surface", -1).first;
    for (size_t s = 0; s < surfaces.size(); ++s)
      append(all, surfaces[s], &tag, int32_t(s));
    visitor.tag = &tag;
    visitor.surfaces = &all;
  }
  Trimming(const Trimming&) = delete; // the visitor points into it
};

} // namespace

namespace {

std::vector<TriangleMesh> clipTogether(const std::vector<TriangleMesh>& surfaces,
                                       const TriangleMesh& model) {
  std::vector<TriangleMesh> out(surfaces.size());
  Trimming t(surfaces, model);
  if (t.all.number_of_faces() == 0)
    return out;
  PMP::clip(t.all, t.clipper, CGAL::parameters::clip_volume(false).visitor(t.visitor),
            CGAL::parameters::do_not_modify(true));
  extract(t.all, t.tag, out, nullptr, [](Face) { return 0; });
  return out;
}

Eigen::Vector3d centroidOf(const Mesh& m, Face f) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Point& p : cornersOf(m, f))
    c += Eigen::Vector3d(p.x(), p.y(), p.z()) / 3.0;
  return c;
}

bool insideOf(const CGAL::Side_of_triangle_mesh<Mesh, Kernel>& inside, const Eigen::Vector3d& c) {
  return inside(Point(c.x(), c.y(), c.z())) == CGAL::ON_BOUNDED_SIDE;
}

// The model's inside test, built when first needed (only the fallbacks below need it).
class InsideTest {
public:
  explicit InsideTest(const TriangleMesh& model) : model_(model) {}
  bool operator()(const Eigen::Vector3d& c) {
    if (!side_) {
      append(mesh_, model_, nullptr, 0);
      side_.emplace(mesh_);
    }
    return insideOf(*side_, c);
  }

private:
  const TriangleMesh& model_;
  Mesh mesh_;
  std::optional<CGAL::Side_of_triangle_mesh<Mesh, Kernel>> side_;
};

std::vector<TriangleMesh>
cutTogether(const std::vector<TriangleMesh>& surfaces, const TriangleMesh& model,
            const std::function<bool(const Eigen::Vector3d&)>& keepOutside,
            std::vector<std::vector<uint8_t>>& outside) {
  std::vector<TriangleMesh> out(surfaces.size());
  outside.assign(surfaces.size(), {});
  Trimming t(surfaces, model);
  if (t.all.number_of_faces() == 0)
    return out;
  // The surfaces get edges along the model's surface; no face then straddles it, and each is
  // inside or outside as its centroid is.
  PMP::corefine(t.all, t.clipper, CGAL::parameters::visitor(t.visitor),
                CGAL::parameters::do_not_modify(true));
  const CGAL::Side_of_triangle_mesh<Mesh, Kernel> inside(t.clipper);
  extract(t.all, t.tag, out, &outside, [&](Face f) {
    const Eigen::Vector3d c = centroidOf(t.all, f);
    if (insideOf(inside, c))
      return 0;
    return keepOutside(c) ? 1 : -1;
  });
  return out;
}

// Where corefinement fails on a group of surfaces (CGAL throws on intersections it does not
// handle, such as a surface's near-coincident sheets), each surface is trimmed alone; one it
// fails on too keeps its faces whose centroid the model's inside test keeps (its edges then
// follow its triangles, not the model's surface), and is counted in `fallbacks`.
template <class Together, class ByInsideTest>
std::vector<TriangleMesh> oneByOne(const std::vector<TriangleMesh>& surfaces, Together together,
                                   ByInsideTest byInsideTest, int64_t* fallbacks, bool exact) {
  if (exact) {
    try {
      return together(surfaces, std::vector<size_t>{});
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception&) {
    }
  }
  std::vector<TriangleMesh> out(surfaces.size());
  for (size_t s = 0; s < surfaces.size(); ++s) {
    if (exact) {
      try {
        out[s] = std::move(together({surfaces[s]}, std::vector<size_t>{s})[0]);
        continue;
      } catch (const std::bad_alloc&) {
        throw;
      } catch (const std::exception&) {
      }
    }
    out[s] = byInsideTest(s);
    if (fallbacks && !surfaces[s].triangles.empty())
      ++*fallbacks;
  }
  return out;
}

// The faces of `surface` whose centroid `keep` accepts (flag 0 inside, 1 outside kept).
TriangleMesh keptFaces(const TriangleMesh& surface,
                       const std::function<int(const Eigen::Vector3d&)>& keep,
                       std::vector<uint8_t>* flags) {
  TriangleMesh out;
  std::vector<int32_t> index(surface.vertices.size(), -1);
  for (const auto& t : surface.triangles) {
    const Eigen::Vector3d c = (surface.vertices[size_t(t[0])] + surface.vertices[size_t(t[1])] +
                               surface.vertices[size_t(t[2])]) /
                              3.0;
    const int flag = keep(c);
    if (flag < 0)
      continue;
    std::array<int32_t, 3> f{};
    for (int k = 0; k < 3; ++k) {
      int32_t& i = index[size_t(t[size_t(k)])];
      if (i < 0) {
        i = int32_t(out.vertices.size());
        out.vertices.push_back(surface.vertices[size_t(t[size_t(k)])]);
      }
      f[size_t(k)] = i;
    }
    out.triangles.push_back(f);
    if (flags)
      flags->push_back(uint8_t(flag));
  }
  return out;
}

} // namespace

std::vector<TriangleMesh> clipInside(const std::vector<TriangleMesh>& surfaces,
                                     const TriangleMesh& model, int64_t* fallbacks, bool exact) {
  return guarded("trim the working surfaces by the model", [&] {
    InsideTest inside(model);
    return oneByOne(
        surfaces,
        [&](const std::vector<TriangleMesh>& group, const std::vector<size_t>&) {
          return clipTogether(group, model);
        },
        [&](size_t s) {
          return keptFaces(
              surfaces[s], [&](const Eigen::Vector3d& c) { return inside(c) ? 0 : -1; }, nullptr);
        },
        fallbacks, exact);
  });
}

std::vector<TriangleMesh> cutAtModel(const std::vector<TriangleMesh>& surfaces,
                                     const TriangleMesh& model,
                                     const std::function<bool(const Eigen::Vector3d&)>& keepOutside,
                                     std::vector<std::vector<uint8_t>>& outside, int64_t* fallbacks,
                                     bool exact) {
  return guarded("cut the working surfaces at the model", [&] {
    InsideTest inside(model);
    outside.assign(surfaces.size(), {});
    return oneByOne(
        surfaces,
        [&](const std::vector<TriangleMesh>& group, const std::vector<size_t>& which) {
          std::vector<std::vector<uint8_t>> flags;
          std::vector<TriangleMesh> out = cutTogether(group, model, keepOutside, flags);
          if (which.empty())
            outside = std::move(flags);
          else
            outside[which[0]] = std::move(flags[0]);
          return out;
        },
        [&](size_t s) {
          outside[s].clear();
          return keptFaces(
              surfaces[s],
              [&](const Eigen::Vector3d& c) {
                if (inside(c))
                  return 0;
                return keepOutside(c) ? 1 : -1;
              },
              &outside[s]);
        },
        fallbacks, exact);
  });
}

bool corefinementSafe(const TriangleMesh& model) {
  return guarded("check the model for corefinement", [&]() -> bool {
    Mesh m;
    return toMesh(model, m) && CGAL::is_closed(m) && !PMP::does_self_intersect(m);
  });
}

std::vector<double> distancesTo(const TriangleMesh& mesh,
                                const std::vector<Eigen::Vector3d>& points) {
  return guarded("measure distances to a mesh", [&]() -> std::vector<double> {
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
  });
}

struct ModelInside::State {
  Mesh mesh;
  std::optional<CGAL::Side_of_triangle_mesh<Mesh, Kernel>> side;
};

ModelInside::ModelInside(const TriangleMesh& model) : state_(std::make_unique<State>()) {
  guarded("build the model's inside test", [&] {
    append(state_->mesh, model, nullptr, 0);
    state_->side.emplace(state_->mesh);
  });
}

ModelInside::~ModelInside() = default;

bool ModelInside::operator()(const Eigen::Vector3d& p) const {
  return guarded("test a point against the model", [&] {
    return state_->side->operator()(Point(p.x(), p.y(), p.z())) == CGAL::ON_BOUNDED_SIDE;
  });
}

bool meshesIntersect(const TriangleMesh& a, const TriangleMesh& b) {
  return guarded("test two meshes for intersection", [&]() -> bool {
    Mesh ma, mb;
    append(ma, a, nullptr, 0);
    append(mb, b, nullptr, 0);
    if (ma.number_of_faces() == 0 || mb.number_of_faces() == 0)
      return false;
    return PMP::do_intersect(ma, mb);
  });
}

namespace {

// Whether two triangles that self_intersections reports cross anywhere but at the corners they
// share by position: a surface pinched at a point (its fans given copies of the vertex there)
// or cut along an edge meets itself only there, which a nozzle rides over.
bool crossBeyondSharedCorners(const Mesh& m, Face f, Face g) {
  const std::array<Point, 3> a = cornersOf(m, f), b = cornersOf(m, g);
  std::array<int, 3> inB{-1, -1, -1}; // a's corner -> the same point of b
  int shared = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[size_t(i)] == b[size_t(j)]) {
        inB[size_t(i)] = j;
        ++shared;
      }
  if (shared == 0 || shared == 3)
    return true;
  const Kernel::Triangle_3 ta(a[0], a[1], a[2]), tb(b[0], b[1], b[2]);
  if (shared == 1) {
    // The edges opposite the shared corner must miss the other triangle.
    int i = 0, j = 0;
    while (inB[size_t(i)] < 0)
      ++i;
    j = inB[size_t(i)];
    const Kernel::Segment_3 ea(a[size_t((i + 1) % 3)], a[size_t((i + 2) % 3)]);
    const Kernel::Segment_3 eb(b[size_t((j + 1) % 3)], b[size_t((j + 2) % 3)]);
    return CGAL::do_intersect(ea, tb) || CGAL::do_intersect(eb, ta);
  }
  // One edge by position: they overlap only if coplanar and on the same side of it.
  int i = 0, j = 0;
  while (inB[size_t(i)] >= 0)
    ++i; // a's corner off the edge
  for (int q = 0; q < 3; ++q)
    if (std::find(inB.begin(), inB.end(), q) == inB.end())
      j = q; // b's corner off the edge
  const Point& p = a[size_t((i + 1) % 3)];
  const Point& q = a[size_t((i + 2) % 3)];
  return CGAL::coplanar(p, q, a[size_t(i)], b[size_t(j)]) &&
         CGAL::coplanar_orientation(p, q, a[size_t(i)], b[size_t(j)]) == CGAL::POSITIVE;
}

} // namespace

std::vector<int32_t> selfIntersectingTriangles(const TriangleMesh& surface,
                                               const std::vector<int32_t>& region,
                                               int32_t regions) {
  return guarded("find a surface's self-intersections", [&]() -> std::vector<int32_t> {
    const bool one = region.empty();
    const size_t count = size_t(one ? 1 : std::max(0, regions));
    std::vector<int32_t> out;
    Mesh m;
    const std::vector<Mesh::Vertex_index> vertices = addVertices(m, surface);
    std::vector<std::vector<Face>> faces(count);
    std::vector<int32_t> triangleOf; // per face
    std::vector<uint8_t> invalid(count, 0);
    for (size_t t = 0; t < surface.triangles.size(); ++t) {
      const auto& f = surface.triangles[t];
      const size_t r = one ? 0 : size_t(region[t]);
      const Face face =
          m.add_face(vertices[size_t(f[0])], vertices[size_t(f[1])], vertices[size_t(f[2])]);
      if (face == Mesh::null_face()) {
        invalid[r] = 1;
        out.push_back(int32_t(t));
        continue;
      }
      faces[r].push_back(face);
      triangleOf.resize(std::max(triangleOf.size(), size_t(face.idx()) + 1), -1);
      triangleOf[face.idx()] = int32_t(t);
    }
    for (size_t r = 0; r < count; ++r) {
      if (invalid[r] || faces[r].empty() || !PMP::does_self_intersect(faces[r], m))
        continue;
      std::vector<std::pair<Face, Face>> pairs;
      PMP::self_intersections(faces[r], m, std::back_inserter(pairs));
      for (const auto& [f, g] : pairs)
        if (crossBeyondSharedCorners(m, f, g)) {
          out.push_back(triangleOf[f.idx()]);
          out.push_back(triangleOf[g.idx()]);
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  });
}

std::vector<std::pair<int32_t, int32_t>> selfIntersections(const TriangleMesh& mesh) {
  return guarded(
      "find the mesh's self-intersections", [&]() -> std::vector<std::pair<int32_t, int32_t>> {
        Mesh m;
        const std::vector<Mesh::Vertex_index> vertices = addVertices(m, mesh);
        std::vector<int32_t> triangleOf;
        for (size_t t = 0; t < mesh.triangles.size(); ++t) {
          const auto& f = mesh.triangles[t];
          Face face =
              m.add_face(vertices[size_t(f[0])], vertices[size_t(f[1])], vertices[size_t(f[2])]);
          if (face == Mesh::null_face()) {
            // At a pinch the fans cannot share the vertex in a half-edge mesh: this triangle gets
            // copies of its corners, which crossBeyondSharedCorners still sees as shared.
            std::array<Mesh::Vertex_index, 3> copies;
            for (int c = 0; c < 3; ++c)
              copies[size_t(c)] = m.add_vertex(m.point(vertices[size_t(f[size_t(c)])]));
            face = m.add_face(copies[0], copies[1], copies[2]);
            if (face == Mesh::null_face())
              continue;
          }
          triangleOf.resize(std::max(triangleOf.size(), size_t(face.idx()) + 1), -1);
          triangleOf[face.idx()] = int32_t(t);
        }
        std::vector<std::pair<Face, Face>> pairs;
        PMP::self_intersections(CGAL::faces(m), m, std::back_inserter(pairs));
        // Shells that touch (a part standing on another, not welded; a wall against a face) meet
        // where one triangle lies on one side of the other's plane, or in it facing the other way:
        // their insides lie apart. Crossing, each triangle has corners on both sides of the other's
        // plane, or the two lie in one plane facing the same way.
        auto sides = [](const std::array<Point, 3>& plane, const std::array<Point, 3>& t) {
          int above = 0, below = 0;
          for (const Point& q : t) {
            const CGAL::Orientation o = CGAL::orientation(plane[0], plane[1], plane[2], q);
            above += o == CGAL::POSITIVE;
            below += o == CGAL::NEGATIVE;
          }
          return std::make_pair(above, below);
        };
        auto crossing = [&](Face f, Face g) {
          const std::array<Point, 3> a = cornersOf(m, f), b = cornersOf(m, g);
          const auto [bAbove, bBelow] = sides(a, b);
          if (bAbove == 0 && bBelow == 0) { // coplanar
            const Kernel::Vector_3 na = CGAL::cross_product(a[1] - a[0], a[2] - a[0]);
            const Kernel::Vector_3 nb = CGAL::cross_product(b[1] - b[0], b[2] - b[0]);
            return na * nb > 0.0;
          }
          const auto [aAbove, aBelow] = sides(b, a);
          return bAbove > 0 && bBelow > 0 && aAbove > 0 && aBelow > 0;
        };
        std::vector<std::pair<int32_t, int32_t>> out;
        for (const auto& [f, g] : pairs)
          if (crossing(f, g) && crossBeyondSharedCorners(m, f, g))
            out.emplace_back(std::min(triangleOf[f.idx()], triangleOf[g.idx()]),
                             std::max(triangleOf[f.idx()], triangleOf[g.idx()]));
        std::sort(out.begin(), out.end());
        return out;
      });
}

std::vector<uint8_t> selfIntersectingRegions(const TriangleMesh& surface,
                                             const std::vector<int32_t>& region, int32_t regions) {
  return guarded("find the surfaces' self-intersecting regions", [&]() -> std::vector<uint8_t> {
    std::vector<uint8_t> bad(size_t(region.empty() ? 1 : std::max(0, regions)), 0);
    for (int32_t t : selfIntersectingTriangles(surface, region, regions))
      bad[region.empty() ? 0 : size_t(region[size_t(t)])] = 1;
    return bad;
  });
}

} // namespace accrete::core::cgal
