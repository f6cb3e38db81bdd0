#pragma once

// Small geometric kernels shared by the stages.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace accrete::core {

// The point of the triangle (a, b, c) nearest to p, by the Voronoi regions of its vertices,
// edges and face (Ericson, Real-Time Collision Detection §5.1.5).
inline Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0)
    return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3)
    return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
    return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6)
    return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
    return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

inline double squaredDistanceToTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return (closestPointOnTriangle(p, a, b, c) - p).squaredNorm();
}

// Squared distance from p to the segment a-b.
inline double squaredDistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l = ab.squaredNorm();
  const double t = l > 0.0 ? std::clamp((p - a).dot(ab) / l, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

// Whether the projections of the triangle and of the box [-half, half] onto `axis` are apart.
inline bool axisSeparates(const Eigen::Vector3d& axis, const Eigen::Vector3d& v0,
                          const Eigen::Vector3d& v1, const Eigen::Vector3d& v2,
                          const Eigen::Vector3d& half) {
  const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
  const double r =
      half.x() * std::abs(axis.x()) + half.y() * std::abs(axis.y()) + half.z() * std::abs(axis.z());
  return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
}

// Whether the triangle (relative to the box's centre) meets the closed box [-half, half], by the
// separating axis theorem (Akenine-Moller 2001): touching counts.
inline bool triangleOverlapsBox(const Eigen::Vector3d& v0, const Eigen::Vector3d& v1,
                                const Eigen::Vector3d& v2, const Eigen::Vector3d& half) {
  for (int a = 0; a < 3; ++a)
    if (std::min({v0[a], v1[a], v2[a]}) > half[a] || std::max({v0[a], v1[a], v2[a]}) < -half[a])
      return false;
  const Eigen::Vector3d e[3] = {v1 - v0, v2 - v1, v0 - v2};
  const Eigen::Vector3d normal = e[0].cross(e[1]);
  if (axisSeparates(normal, v0, v1, v2, half))
    return false;
  for (const Eigen::Vector3d& edge : e)
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(a).cross(edge);
      if (axis.squaredNorm() > 0.0 && axisSeparates(axis, v0, v1, v2, half))
        return false;
    }
  return true;
}

// A key for a cubic cell of a spatial hash (21 bits per axis).
inline int64_t cellKey(const Eigen::Vector3i& c) {
  return (int64_t(c.x()) & 0x1FFFFF) | ((int64_t(c.y()) & 0x1FFFFF) << 21) |
         ((int64_t(c.z()) & 0x1FFFFF) << 42);
}

} // namespace accrete::core
