#include "accrete/core/platform.h"

#include "../cgal/convex_hull.h"
#include "accrete/core/errors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace accrete::core {

namespace {

// Points of the triangle (a, b, c) with z <= h (Sutherland-Hodgman against one plane).
void clipBelow(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
               double h, std::vector<Eigen::Vector2d>& out) {
  const Eigen::Vector3d* poly[3] = {&a, &b, &c};
  for (int e = 0; e < 3; ++e) {
    const Eigen::Vector3d& p = *poly[e];
    const Eigen::Vector3d& q = *poly[(e + 1) % 3];
    const bool pIn = p.z() <= h;
    const bool qIn = q.z() <= h;
    if (pIn)
      out.push_back(p.head<2>());
    if (pIn != qIn) {
      const double t = (h - p.z()) / (q.z() - p.z());
      out.push_back((p + t * (q - p)).head<2>());
    }
  }
}

// The Minkowski sum of a convex hull with a disc of radius margin, as a 32-gon per vertex whose
// edges stay outside the disc (circumscribed), so the margin is never less than asked.
std::vector<Eigen::Vector2d> grownHull(const std::vector<Eigen::Vector2d>& hull, double margin) {
  if (!(margin > 0.0))
    return hull;
  constexpr int kSides = 32;
  const double radius = margin / std::cos(std::numbers::pi / kSides);
  std::vector<Eigen::Vector2d> grown;
  grown.reserve(hull.size() * kSides);
  for (const Eigen::Vector2d& p : hull)
    for (int s = 0; s < kSides; ++s) {
      const double angle = 2.0 * std::numbers::pi * (s + 0.5) / kSides;
      grown.push_back(p + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
    }
  return cgal::convexHull2(grown);
}

} // namespace

double Platform::area() const {
  double twice = 0.0;
  for (size_t i = 0; i < outline.size(); ++i) {
    const Eigen::Vector2d& p = outline[i];
    const Eigen::Vector2d& q = outline[(i + 1) % outline.size()];
    twice += p.x() * q.y() - q.x() * p.y();
  }
  return twice / 2.0;
}

Eigen::Vector2d Platform::centre() const {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : outline)
    c += p / double(std::max<size_t>(1, outline.size()));
  return c;
}

bool Platform::contains(const Eigen::Vector2d& p) const {
  if (outline.size() < 3)
    return false;
  for (size_t i = 0; i < outline.size(); ++i) {
    const Eigen::Vector2d& u = outline[i];
    const Eigen::Vector2d& w = outline[(i + 1) % outline.size()];
    if ((w.x() - u.x()) * (p.y() - u.y()) - (w.y() - u.y()) * (p.x() - u.x()) < 0.0)
      return false;
  }
  return true;
}

Platform computePlatform(const TriangleMesh& placed, double contactHeight,
                         const PlatformOptions& options) {
  Platform platform;
  platform.thickness = options.thickness;
  if (options.size) {
    const Eigen::Vector2d half = *options.size / 2.0;
    if (!(half.array() > 0.0).all() || !half.allFinite())
      throw Error("platform size must be positive");
    platform.automatic = false;
    platform.outline = {
        {-half.x(), -half.y()}, {half.x(), -half.y()}, {half.x(), half.y()}, {-half.x(), half.y()}};
    return platform;
  }

  ACCRETE_ASSERT(contactHeight > 0.0, "contact height must be positive");
  const double margin = options.margin >= 0.0 ? options.margin : contactHeight;
  platform.margin = margin;

  // The footprint of the first layer: the solid's section 0 <= z <= contactHeight. Its convex
  // hull is the hull of the surface inside the slab, since the section's boundary lies on it.
  std::vector<Eigen::Vector2d> footprint;
  for (const auto& f : placed.triangles) {
    const Eigen::Vector3d& a = placed.vertices[f[0]];
    const Eigen::Vector3d& b = placed.vertices[f[1]];
    const Eigen::Vector3d& c = placed.vertices[f[2]];
    if (std::min({a.z(), b.z(), c.z()}) <= contactHeight)
      clipBelow(a, b, c, contactHeight, footprint);
  }
  ACCRETE_ASSERT(!footprint.empty(), "a placed mesh touches z = 0");
  const std::vector<Eigen::Vector2d> hull = cgal::convexHull2(footprint);

  platform.outline = grownHull(hull, margin);
  return platform;
}

Platform widenedPlatform(const Platform& platform, const std::vector<Eigen::Vector2d>& footprint) {
  ACCRETE_ASSERT(platform.automatic, "only an automatic plate follows the footprint");
  if (footprint.empty())
    return platform;
  Platform out = platform;
  std::vector<Eigen::Vector2d> points = grownHull(cgal::convexHull2(footprint), platform.margin);
  points.insert(points.end(), platform.outline.begin(), platform.outline.end());
  out.outline = cgal::convexHull2(points);
  return out;
}

} // namespace accrete::core
