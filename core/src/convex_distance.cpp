#include "accrete/core/convex_distance.h"

#include <Eigen/Geometry>

#include <algorithm>

namespace accrete::core {

namespace {

// The part of d across `axis` (unit), scaled to `radius`; zero when d is along the axis.
Eigen::Vector3d across(const Eigen::Vector3d& d, const Eigen::Vector3d& axis, double radius) {
  const Eigen::Vector3d perpendicular = d - d.dot(axis) * axis;
  const double n = perpendicular.norm();
  return n > 1e-12 ? Eigen::Vector3d(perpendicular * (radius / n)) : Eigen::Vector3d::Zero();
}

} // namespace

Eigen::Vector3d ConvexCone::support(const Eigen::Vector3d& d) const {
  const Eigen::Vector3d narrow = base + across(d, axis, radius0);
  const Eigen::Vector3d wide = base + height * axis + across(d, axis, radius1);
  return d.dot(wide) > d.dot(narrow) ? wide : narrow;
}

Eigen::Vector3d ConvexCylinder::support(const Eigen::Vector3d& d) const {
  return (d.dot(axis) > 0.0 ? base + height * axis : base) + across(d, axis, radius);
}

Eigen::Vector3d ConvexPrism::support(const Eigen::Vector3d& d) const {
  size_t best = 0;
  double reach = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < outline.size(); ++i) {
    const double r = d.x() * outline[i].x() + d.y() * outline[i].y();
    if (r > reach) {
      reach = r;
      best = i;
    }
  }
  const Eigen::Vector2d& p = outline.empty() ? Eigen::Vector2d::Zero().eval() : outline[best];
  return {p.x(), p.y(), d.z() > 0.0 ? zMax : zMin};
}

Eigen::Vector3d ConvexPrism::centre() const {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : outline)
    c += p / double(std::max<size_t>(1, outline.size()));
  return {c.x(), c.y(), 0.5 * (zMin + zMax)};
}

namespace detail {

namespace {

using Vec = Eigen::Vector3d;

// Closest point of the triangle (a, b, c) to the origin by its Voronoi regions (Ericson,
// Real-Time Collision Detection §5.1.5); `keep` receives the vertices (0..2) that span it.
Vec nearestOnTriangle(const Vec& a, const Vec& b, const Vec& c, std::array<int, 3>& keep,
                      int& kept) {
  const Vec ab = b - a, ac = c - a, ap = -a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    keep = {0, 0, 0}, kept = 1;
    return a;
  }
  const Vec bp = -b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    keep = {1, 0, 0}, kept = 1;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    keep = {0, 1, 0}, kept = 2;
    return a + (d1 / (d1 - d3)) * ab;
  }
  const Vec cp = -c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    keep = {2, 0, 0}, kept = 1;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    keep = {0, 2, 0}, kept = 2;
    return a + (d2 / (d2 - d6)) * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    keep = {1, 2, 0}, kept = 2;
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double sum = va + vb + vc;
  keep = {0, 1, 2}, kept = 3;
  if (!(std::abs(sum) > 0.0)) // a degenerate triangle: its first edge will do
    return a + std::clamp(d1 / std::max(1e-300, ab.squaredNorm()), 0.0, 1.0) * ab;
  return a + ab * (vb / sum) + ac * (vc / sum);
}

} // namespace

bool nearestOnSimplex(std::array<Vec, 4>& s, int& size, Vec& v) {
  switch (size) {
  case 1:
    v = s[0];
    return true;
  case 2: {
    const Vec ab = s[1] - s[0];
    const double l = ab.squaredNorm();
    const double t = l > 0.0 ? std::clamp(-s[0].dot(ab) / l, 0.0, 1.0) : 1.0;
    v = s[0] + t * ab;
    if (t <= 0.0)
      size = 1;
    else if (t >= 1.0)
      s[0] = s[1], size = 1;
    return true;
  }
  case 3: {
    std::array<int, 3> keep{};
    int kept = 0;
    v = nearestOnTriangle(s[0], s[1], s[2], keep, kept);
    const std::array<Vec, 4> old = s;
    for (int i = 0; i < kept; ++i)
      s[size_t(i)] = old[size_t(keep[size_t(i)])];
    size = kept;
    return true;
  }
  default: {
    // The origin is inside unless it lies beyond one of the faces (Ericson §5.1.6): the
    // nearest of the faces it lies beyond.
    static constexpr int kFaces[4][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}};
    double best = std::numeric_limits<double>::infinity();
    std::array<Vec, 4> chosen = s;
    int chosenSize = 0;
    bool outside = false;
    for (const auto& f : kFaces) {
      const Vec& a = s[size_t(f[0])];
      const Vec& b = s[size_t(f[1])];
      const Vec& c = s[size_t(f[2])];
      const Vec& d = s[size_t(f[3])];
      const Vec n = (b - a).cross(c - a);
      const double origin = (-a).dot(n), opposite = (d - a).dot(n);
      // Beyond the face, or a flat tetrahedron whose faces all have to be tried.
      if (origin * opposite > 0.0 && std::abs(opposite) > 1e-18 * n.squaredNorm())
        continue;
      outside = true;
      std::array<int, 3> keep{};
      int kept = 0;
      const Vec q = nearestOnTriangle(a, b, c, keep, kept);
      if (q.squaredNorm() < best) {
        best = q.squaredNorm();
        v = q;
        const std::array<int, 3> corner = {f[0], f[1], f[2]};
        for (int i = 0; i < kept; ++i)
          chosen[size_t(i)] = s[size_t(corner[size_t(keep[size_t(i)])])];
        chosenSize = kept;
      }
    }
    if (!outside) {
      v = Vec::Zero();
      return false;
    }
    s = chosen;
    size = chosenSize;
    return true;
  }
  }
}

} // namespace detail

} // namespace accrete::core
