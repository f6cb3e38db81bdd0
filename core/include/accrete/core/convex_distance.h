#pragma once

// Distances between convex solids given by their support mappings (the point of the solid
// farthest along a direction), by the GJK algorithm (Gilbert, Johnson and Keerthi 1988, with
// van den Bergen's termination test). Used by the plan's verification, which checks the print
// head, the arm's links and the cell with geometry of its own.

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace accrete::core {

struct ConvexPoint {
  Eigen::Vector3d p;
  Eigen::Vector3d support(const Eigen::Vector3d&) const { return p; }
  Eigen::Vector3d centre() const { return p; }
};

struct ConvexSegment {
  Eigen::Vector3d a, b;
  Eigen::Vector3d support(const Eigen::Vector3d& d) const { return d.dot(b - a) > 0.0 ? b : a; }
  Eigen::Vector3d centre() const { return 0.5 * (a + b); }
};

// A solid (truncated) cone: the centre of its narrow end, the unit axis towards the wide one,
// its height along the axis and the radii of its ends (a cone with its apex at `base` when the
// first is 0).
struct ConvexCone {
  Eigen::Vector3d base, axis;
  double height = 0.0, radius0 = 0.0, radius1 = 0.0;
  Eigen::Vector3d support(const Eigen::Vector3d& d) const;
  Eigen::Vector3d centre() const { return base + 0.6 * height * axis; }
};

// A solid cylinder: the centre of one end disc, the unit axis towards the other, the length
// along the axis and the radius.
struct ConvexCylinder {
  Eigen::Vector3d base, axis;
  double height = 0.0, radius = 0.0;
  Eigen::Vector3d support(const Eigen::Vector3d& d) const;
  Eigen::Vector3d centre() const { return base + 0.5 * height * axis; }
};

// A prism over a convex polygon (counter-clockwise, seen from +z) between two heights, in its
// own axis-aligned frame.
struct ConvexPrism {
  std::vector<Eigen::Vector2d> outline;
  double zMin = 0.0, zMax = 0.0;
  Eigen::Vector3d support(const Eigen::Vector3d& d) const;
  Eigen::Vector3d centre() const;
};

namespace detail {
// The point of the simplex's hull nearest the origin; the simplex (its newest point last) is
// reduced to the fewest points whose hull holds it. Returns false when the origin lies inside
// a tetrahedron (the solids overlap).
bool nearestOnSimplex(std::array<Eigen::Vector3d, 4>& simplex, int& size, Eigen::Vector3d& v);
} // namespace detail

// The distance between two convex solids, 0 when they overlap, to within about 1e-6 mm. Once
// the distance is known to be below `below` (an upper bound under it) or above `above` (a lower
// bound over it) the search stops and returns that bound, which lies on the same side: callers
// that only compare against a threshold pass it as both.
template <class A, class B>
double convexDistance(const A& a, const B& b, double below = 0.0,
                      double above = std::numeric_limits<double>::infinity()) {
  std::array<Eigen::Vector3d, 4> simplex;
  int size = 0;
  Eigen::Vector3d v = a.centre() - b.centre();
  if (v.squaredNorm() < 1e-24)
    v = Eigen::Vector3d::UnitX();
  double lower = 0.0; // the best lower bound so far
  for (int iteration = 0; iteration < 64; ++iteration) {
    // The support point of the Minkowski difference A - B opposite to v.
    const Eigen::Vector3d w = a.support(-v) - b.support(v);
    const double vv = v.squaredNorm(), vw = v.dot(w);
    const double norm = std::sqrt(vv);
    // The plane through w normal to v separates the origin from A - B: a lower bound.
    if (vw > 0.0 && vw / norm > above)
      return vw / norm;
    lower = std::max(lower, vw / norm);
    if (vv - vw <= 1e-12 * vv + 1e-12)
      return norm;
    bool repeated = false;
    for (int i = 0; i < size; ++i)
      repeated |= (simplex[size_t(i)] - w).squaredNorm() < 1e-24;
    if (repeated)
      return norm;
    simplex[size_t(size++)] = w;
    if (!detail::nearestOnSimplex(simplex, size, v))
      // The origin seems inside a tetrahedron, but a plane already separates it from A - B: the
      // tetrahedron is flat (points the search added as it crept to the nearest point, between
      // curved supports such as two cylinders' rims), and v was as near as it gets.
      return lower > 1e-9 ? norm : 0.0;
    const double distance = v.norm();
    if (distance < 1e-12)
      return 0.0;
    if (distance < below)
      return distance;
  }
  return v.norm();
}

} // namespace accrete::core
