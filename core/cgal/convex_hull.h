#pragma once

// Plain-type entry points to CGAL's hull algorithms; CGAL headers stay inside core/cgal/.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace accrete::core::cgal {

// Convex hull of points in the plane, counter-clockwise, starting at the lexicographically
// smallest point, collinear points dropped (CGAL::convex_hull_2, Akl-Toussaint).
std::vector<Eigen::Vector2d> convexHull2(const std::vector<Eigen::Vector2d>& points);

// A convex polytope's boundary: vertices and outward (counter-clockwise) triangles.
struct Polytope3 {
  int dimension = -1; // of the affine hull of the input: -1 empty, 0 point, 1 segment, 2 polygon
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int32_t, 3>> triangles; // empty unless dimension == 3
};

// Convex hull of points in space (CGAL::convex_hull_3, quickhull with exact predicates).
Polytope3 convexHull3(const std::vector<Eigen::Vector3d>& points);

// Sign of det[b - a, c - a, d - a], exactly (CGAL's filtered predicate): +1 when d lies on
// the side of the plane (a, b, c) that (b - a) x (c - a) points to, 0 when coplanar.
int orientation(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const Eigen::Vector3d& d);

} // namespace accrete::core::cgal
