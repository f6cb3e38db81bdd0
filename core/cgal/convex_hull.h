#pragma once

// Plain-type entry points to CGAL's hull algorithms; CGAL headers stay inside core/cgal/.

#include <Eigen/Core>

#include <vector>

namespace accrete::core::cgal {

// Convex hull of points in the plane, counter-clockwise, starting at the lexicographically
// smallest point, collinear points dropped (CGAL::convex_hull_2, Akl-Toussaint).
std::vector<Eigen::Vector2d> convexHull2(const std::vector<Eigen::Vector2d>& points);

} // namespace accrete::core::cgal
