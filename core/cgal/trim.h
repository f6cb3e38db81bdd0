#pragma once

// Plain-type entry points to CGAL's Polygon Mesh Processing and AABB trees for the working
// surfaces; the slow-to-compile CGAL headers stay in trim.cpp.

#include "accrete/core/mesh.h"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace accrete::core::cgal {

// The parts of each surface inside the closed `model` (PMP::clip by corefinement, all surfaces
// at once): their new boundaries lie on the model's surface. Returned in the same order. Where
// corefinement fails, the surfaces are trimmed one by one, and one it fails on alone keeps the
// faces whose centroid is inside the model, counted in `fallbacks`.
// With `exact` false (a model corefinement cannot take, see corefinementSafe), every surface is
// trimmed by the inside test.
std::vector<TriangleMesh> clipInside(const std::vector<TriangleMesh>& surfaces,
                                     const TriangleMesh& model, int64_t* fallbacks = nullptr,
                                     bool exact = true);

// Each surface cut along the closed `model`'s surface (PMP::corefine): the faces inside it, and
// those outside for which `keepOutside(centroid)` holds, flagged 1 in `outside` (one flag per
// returned triangle). Returned in the same order; failures as clipInside's.
std::vector<TriangleMesh> cutAtModel(const std::vector<TriangleMesh>& surfaces,
                                     const TriangleMesh& model,
                                     const std::function<bool(const Eigen::Vector3d&)>& keepOutside,
                                     std::vector<std::vector<uint8_t>>& outside,
                                     int64_t* fallbacks = nullptr, bool exact = true);

// Whether corefinement can cut along the closed `model`: a valid polygon mesh whose faces meet
// only along the edges and vertices they share (PMP::does_self_intersect). A solid whose shells
// touch without being welded (a slab standing on a stem) is not, and CGAL's corefinement is
// undefined on it (it crashes).
bool corefinementSafe(const TriangleMesh& model);

// The distance from each point to the nearest point of `mesh` (an AABB tree); infinity when
// the mesh is empty.
std::vector<double> distancesTo(const TriangleMesh& mesh,
                                const std::vector<Eigen::Vector3d>& points);

// The closed `model`'s inside test (Side_of_triangle_mesh on an AABB tree, built once): a point
// on its surface is not inside. Queries may come from several threads.
class ModelInside {
public:
  explicit ModelInside(const TriangleMesh& model);
  ~ModelInside();
  ModelInside(const ModelInside&) = delete;
  ModelInside& operator=(const ModelInside&) = delete;
  bool operator()(const Eigen::Vector3d& p) const;

private:
  struct State;
  std::unique_ptr<State> state_;
};

// Whether two triangle meshes intersect (PMP::do_intersect; touching counts).
bool meshesIntersect(const TriangleMesh& a, const TriangleMesh& b);

// Which regions of a surface (region[t] of each triangle, 0 .. regions - 1; all one region when
// `region` is empty) intersect themselves other than along the edges and vertices their
// triangles share, by index or by position (PMP::self_intersections), or are no valid polygon mesh
// (a triangle that cannot join its neighbours: an edge of three triangles, or two facing opposite
// ways). One flag per region.
std::vector<uint8_t> selfIntersectingRegions(const TriangleMesh& surface,
                                             const std::vector<int32_t>& region, int32_t regions);
// The triangles that make them so, ascending: both of each pair crossing beyond the corners
// they share, and those that cannot join their neighbours.
std::vector<int32_t> selfIntersectingTriangles(const TriangleMesh& surface,
                                               const std::vector<int32_t>& region, int32_t regions);

// The pairs of a closed mesh's triangles that cross beyond the corners they share by position
// (PMP::self_intersections): two shells overlapping, a shell folded through itself. A vertex
// where two fans of triangles meet (a pinch, which a solid may have) is no crossing, nor are
// two shells that touch (one triangle on one side of the other's plane, or in it facing the
// other way: a part standing on another, not welded).
std::vector<std::pair<int32_t, int32_t>> selfIntersections(const TriangleMesh& mesh);

} // namespace accrete::core::cgal
