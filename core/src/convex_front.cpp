#include "accrete/core/convex_front.h"

#include "../cgal/convex_hull.h"

#include <Eigen/Geometry>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace accrete::core {

ConvexPolyhedron ConvexPolyhedron::hullOf(const std::vector<Eigen::Vector3d>& points) {
  cgal::Polytope3 hull = cgal::convexHull3(points);
  return fromBoundary(hull.dimension, std::move(hull.vertices), std::move(hull.triangles));
}

ConvexPolyhedron ConvexPolyhedron::fromBoundary(int dimension,
                                                std::vector<Eigen::Vector3d> vertices,
                                                std::vector<std::array<int32_t, 3>> triangles) {
  ConvexPolyhedron out;
  out.dimension_ = dimension;
  out.vertices_ = std::move(vertices);
  out.triangles_ = std::move(triangles);

  // One plane per triangle, then coplanar triangles merged: a hull of lattice points has large
  // flat facets split into many triangles.
  std::vector<HalfSpace> planes;
  planes.reserve(out.triangles_.size());
  for (const auto& t : out.triangles_) {
    const Eigen::Vector3d& a = out.vertices_[t[0]];
    const Eigen::Vector3d n = (out.vertices_[t[1]] - a).cross(out.vertices_[t[2]] - a);
    const double length = n.norm();
    if (!(length > 0.0))
      continue;
    const Eigen::Vector3d unit = n / length;
    planes.push_back({unit, -unit.dot(a)});
  }
  std::sort(planes.begin(), planes.end(), [](const HalfSpace& p, const HalfSpace& q) {
    return std::tie(p.normal.x(), p.normal.y(), p.normal.z(), p.offset) <
           std::tie(q.normal.x(), q.normal.y(), q.normal.z(), q.offset);
  });
  double scale = 1.0;
  for (const Eigen::Vector3d& v : out.vertices_)
    scale = std::max(scale, v.cwiseAbs().maxCoeff());
  for (const HalfSpace& p : planes) {
    if (!out.facets_.empty()) {
      const HalfSpace& last = out.facets_.back();
      if ((last.normal - p.normal).cwiseAbs().maxCoeff() < 1e-12 &&
          std::abs(last.offset - p.offset) < 1e-12 * scale)
        continue;
    }
    out.facets_.push_back(p);
  }
  return out;
}

double ConvexPolyhedron::signedDistance(const Eigen::Vector3d& p) const {
  double worst = -std::numeric_limits<double>::infinity();
  for (const HalfSpace& f : facets_)
    worst = std::max(worst, f.signedDistance(p));
  return worst;
}

LatticeFrame::LatticeFrame(const VoxelGrid& world) : origin(world.origin) {
  grid.dims = world.dims;
  grid.width = kCellWidth;
  grid.origin = Eigen::Vector3d::Zero();
  unitsPerMm = kCellWidth / world.width;
}

int64_t InsideColumns::count() const {
  int64_t n = 0;
  for (size_t c = 0; c < lo_.size(); ++c)
    n += std::max(0, hi_[c] - lo_[c] + 1);
  return n;
}

namespace {

// Exact bitwise identity of vectors, to find a dual point again among a hull's vertices.
struct VectorBitsHash {
  size_t operator()(const Eigen::Vector3d& v) const {
    size_t h = 0;
    for (int i = 0; i < 3; ++i)
      h = h * 1000003u ^ std::hash<double>()(v[i]);
    return h;
  }
};
struct VectorBitsEqual {
  bool operator()(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    return a.x() == b.x() && a.y() == b.y() && a.z() == b.z();
  }
};

// A point strictly inside every half-space n . x + d + eps <= 0, by relaxation from the centroid
// (Agmon-Motzkin): each step moves onto the most violated plane, a little past it.
bool findInteriorPoint(const ConvexPolyhedron& hull, double eps, double margin,
                       Eigen::Vector3d& point) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : hull.vertices())
    c += v;
  c /= double(hull.vertices().size());
  for (int iteration = 0; iteration < 200; ++iteration) {
    double worst = -std::numeric_limits<double>::infinity();
    const HalfSpace* violated = nullptr;
    for (const HalfSpace& f : hull.facets()) {
      const double s = f.signedDistance(c) + eps;
      if (s > worst) {
        worst = s;
        violated = &f;
      }
    }
    if (worst < -margin) {
      point = c;
      return true;
    }
    c -= (worst + 2.0 * margin) * violated->normal;
  }
  return false;
}

} // namespace

InsideColumns InsideColumns::build(const ConvexPolyhedron& hull, double eps,
                                   const VoxelGrid& grid) {
  InsideColumns out;
  out.nx_ = grid.dims.x();
  out.ny_ = grid.dims.y();
  if (hull.dimension() < 3 || hull.facets().empty())
    return out;

  const double w = grid.width;
  const double shrink = eps - 1e-6 * w; // errs towards "inside", also for eps = 0
  const size_t columns = size_t(out.nx_) * size_t(out.ny_);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> zlo(columns, -kInf), zhi(columns, kInf);
  std::vector<uint8_t> covered(columns, 0); // 1: an upper facet, 2: a lower facet

  // Columns whose centre lies within the hull's xy extent.
  Eigen::Vector3d vmin = hull.vertices().front(), vmax = vmin;
  for (const Eigen::Vector3d& v : hull.vertices()) {
    vmin = vmin.cwiseMin(v);
    vmax = vmax.cwiseMax(v);
  }
  auto firstColumn = [&](double x, double o, int n) {
    return std::clamp(int(std::ceil((x - o) / w - 0.5 - 1e-9)), 0, n);
  };
  auto lastColumn = [&](double x, double o, int n) {
    return std::clamp(int(std::floor((x - o) / w - 0.5 + 1e-9)), -1, n - 1);
  };
  const int i0 = firstColumn(vmin.x(), grid.origin.x(), out.nx_);
  const int i1 = lastColumn(vmax.x(), grid.origin.x(), out.nx_);
  const int j0 = firstColumn(vmin.y(), grid.origin.y(), out.ny_);
  const int j1 = lastColumn(vmax.y(), grid.origin.y(), out.ny_);
  if (i0 > i1 || j0 > j1)
    return out;

  Eigen::Vector3d inside;
  const bool haveInterior = findInteriorPoint(hull, shrink, 1e-7 * w, inside);
  if (haveInterior) {
    // The shrunk polyhedron by duality about the interior point o: the half-space
    // n . x + d <= 0 becomes the point n / -(n . o + d), a facet of the polyhedron is a vertex
    // of the dual hull, and a vertex of the polyhedron is a facet of it (o + m / (m . a) for
    // the dual triangle through a with normal m). Only CGAL's hull, robust with exact
    // predicates, is involved; degenerate vertices (more than three planes) just repeat.
    const std::vector<HalfSpace>& facets = hull.facets();
    std::vector<Eigen::Vector3d> dual;
    dual.reserve(facets.size());
    std::unordered_map<Eigen::Vector3d, int32_t, VectorBitsHash, VectorBitsEqual> planeOf;
    for (size_t f = 0; f < facets.size(); ++f) {
      const double h = -(facets[f].signedDistance(inside) + shrink);
      dual.push_back(facets[f].normal / h);
      planeOf.emplace(dual.back(), int32_t(f));
    }
    const cgal::Polytope3 dualHull = cgal::convexHull3(dual);
    std::vector<std::vector<Eigen::Vector2d>> corners(facets.size());
    for (const auto& t : dualHull.triangles) {
      const Eigen::Vector3d& a = dualHull.vertices[t[0]];
      const Eigen::Vector3d m = (dualHull.vertices[t[1]] - a).cross(dualHull.vertices[t[2]] - a);
      const double s = m.dot(a);
      if (!(s > 0.0))
        continue;
      const Eigen::Vector3d vertex = inside + m / s;
      for (int c = 0; c < 3; ++c)
        corners[planeOf.at(dualHull.vertices[t[c]])].push_back(vertex.head<2>());
    }
    for (size_t f = 0; f < facets.size(); ++f) {
      const HalfSpace& plane = facets[f];
      if (corners[f].size() < 3 || std::abs(plane.normal.z()) <= 1e-12)
        continue; // not a facet of the shrunk polyhedron, or vertical: bounds no column
      const std::vector<Eigen::Vector2d> polygon = cgal::convexHull2(corners[f]);
      if (polygon.size() < 3)
        continue;
      Eigen::Vector2d lo = polygon.front(), hi = lo;
      for (const Eigen::Vector2d& p : polygon) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      const int ti0 = std::max(i0, firstColumn(lo.x(), grid.origin.x(), out.nx_));
      const int ti1 = std::min(i1, lastColumn(hi.x(), grid.origin.x(), out.nx_));
      const int tj0 = std::max(j0, firstColumn(lo.y(), grid.origin.y(), out.ny_));
      const int tj1 = std::min(j1, lastColumn(hi.y(), grid.origin.y(), out.ny_));
      const bool upper = plane.normal.z() > 0.0;
      for (int j = tj0; j <= tj1; ++j)
        for (int i = ti0; i <= ti1; ++i) {
          const Eigen::Vector2d q(grid.origin.x() + (i + 0.5) * w, grid.origin.y() + (j + 0.5) * w);
          bool in = true;
          for (size_t e = 0; e < polygon.size() && in; ++e) {
            const Eigen::Vector2d& p0 = polygon[e];
            const Eigen::Vector2d d = polygon[(e + 1) % polygon.size()] - p0, r = q - p0;
            in = d.x() * r.y() - d.y() * r.x() >= -1e-9 * w * d.norm();
          }
          if (!in)
            continue;
          // Every upper plane bounds the column from above, so taking more of them than the
          // one facet over the centre is never wrong; missing it only errs towards "inside".
          const double z =
              -(plane.normal.x() * q.x() + plane.normal.y() * q.y() + plane.offset + shrink) /
              plane.normal.z();
          const size_t col = size_t(i) + size_t(out.nx_) * size_t(j);
          if (upper) {
            zhi[col] = std::min(zhi[col], z);
            covered[col] |= 1;
          } else {
            zlo[col] = std::max(zlo[col], z);
            covered[col] |= 2;
          }
        }
    }
  } else {
    // No point inside the shrunk polyhedron was found (it is thin or empty): solve each
    // column's interval against every facet, exactly.
    tbb::parallel_for(tbb::blocked_range<int>(j0, j1 + 1), [&](const tbb::blocked_range<int>& r) {
      for (int j = r.begin(); j != r.end(); ++j)
        for (int i = i0; i <= i1; ++i) {
          const double x = grid.origin.x() + (i + 0.5) * w, y = grid.origin.y() + (j + 0.5) * w;
          double lo = -kInf, hi = kInf;
          for (const HalfSpace& f : hull.facets()) {
            const double s = f.normal.x() * x + f.normal.y() * y + f.offset + shrink;
            if (f.normal.z() > 1e-12)
              hi = std::min(hi, -s / f.normal.z());
            else if (f.normal.z() < -1e-12)
              lo = std::max(lo, -s / f.normal.z());
            else if (s > 0.0)
              hi = -kInf;
            if (lo > hi)
              break;
          }
          const size_t col = size_t(i) + size_t(out.nx_) * size_t(j);
          zlo[col] = lo;
          zhi[col] = hi;
          covered[col] = lo <= hi ? 3 : 0;
        }
    });
  }

  out.rasterized_ = haveInterior;
  out.lo_.assign(columns, 1);
  out.hi_.assign(columns, 0);
  bool any = false;
  for (size_t col = 0; col < columns; ++col) {
    if (covered[col] != 3 || !(zlo[col] <= zhi[col]))
      continue;
    const double klo = std::ceil((zlo[col] - grid.origin.z()) / w - 0.5 - 1e-9);
    const double khi = std::floor((zhi[col] - grid.origin.z()) / w - 0.5 + 1e-9);
    const int32_t lo = int32_t(std::max(klo, 0.0));
    const int32_t hi = int32_t(std::min(khi, double(grid.dims.z() - 1)));
    if (lo <= hi) {
      out.lo_[col] = lo;
      out.hi_[col] = hi;
      any = true;
    }
  }
  if (!any) {
    out.lo_.clear();
    out.hi_.clear();
  }
  return out;
}

} // namespace accrete::core
