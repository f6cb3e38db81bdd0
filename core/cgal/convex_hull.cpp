#include "convex_hull.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/convex_hull_2.h>

#include <iterator>

namespace accrete::core::cgal {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

std::vector<Eigen::Vector2d> convexHull2(const std::vector<Eigen::Vector2d>& points) {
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
}

} // namespace accrete::core::cgal
