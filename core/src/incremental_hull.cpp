#include "accrete/core/incremental_hull.h"

#include "../cgal/convex_hull.h"
#include "accrete/core/errors.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <limits>

namespace accrete::core {

bool IncrementalHull::visible(const Facet& f, const Eigen::Vector3d& p) const {
  // The stored plane decides clear cases: its normal comes from an exact cross product (the
  // coordinates are lattice integers), so its error is a few ulps of |p| and |offset|. The
  // exact predicate decides the close ones, so that the hull stays consistent however
  // degenerate the points (voxel centres are very).
  const double d = f.normal.dot(p) + f.offset;
  const double bound = 1e-12 * (p.cwiseAbs().sum() + std::abs(f.offset) + 1.0);
  if (d > bound)
    return true;
  if (d < -bound)
    return false;
  return cgal::orientation(points_[f.v[0]], points_[f.v[1]], points_[f.v[2]], p) > 0;
}

int32_t IncrementalHull::addFacet(int32_t a, int32_t b, int32_t c) {
  Facet f;
  f.v = {a, b, c};
  f.adj = {-1, -1, -1};
  const Eigen::Vector3d n = (points_[b] - points_[a]).cross(points_[c] - points_[a]);
  const double length = n.norm();
  f.normal = length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::UnitZ();
  f.offset = -f.normal.dot(points_[a]);
  f.alive = true;
  facets_.push_back(f);
  visitStamp_.push_back(0);
  visitVisible_.push_back(0);
  ++alive_;
  return int32_t(facets_.size() - 1);
}

// Looks for four affinely independent points among those gathered; builds the tetrahedron and
// inserts the others.
bool IncrementalHull::buildSimplex() {
  const size_t n = points_.size();
  size_t a = 0, b = 1;
  while (b < n && points_[b] == points_[a])
    ++b;
  if (b >= n) {
    dimension_ = 0;
    return false;
  }
  // The most nearly non-collinear third point, then the farthest from that plane; the exact
  // predicate has the last word on whether the points span space at all.
  size_t c = n;
  double best = 0.0;
  for (size_t i = b + 1; i < n; ++i) {
    const double area = (points_[b] - points_[a]).cross(points_[i] - points_[a]).squaredNorm();
    if (area > best) {
      best = area;
      c = i;
    }
  }
  if (c == n) {
    dimension_ = 1;
    return false;
  }
  size_t d = n;
  best = 0.0;
  const Eigen::Vector3d normal = (points_[b] - points_[a]).cross(points_[c] - points_[a]);
  for (size_t i = 0; i < n; ++i) {
    const double height = std::abs(normal.dot(points_[i] - points_[a]));
    if (height > best && cgal::orientation(points_[a], points_[b], points_[c], points_[i]) != 0) {
      best = height;
      d = i;
    }
  }
  if (d == n) {
    dimension_ = 2;
    return false;
  }

  // The tetrahedron, each face oriented away from the opposite vertex.
  const int faces[4][4] = {{0, 1, 2, 3}, {0, 3, 1, 2}, {1, 3, 2, 0}, {2, 3, 0, 1}};
  std::vector<Eigen::Vector3d> others;
  for (size_t i = 0; i < n; ++i)
    if (i != a && i != b && i != c && i != d)
      others.push_back(points_[i]);
  std::vector<Eigen::Vector3d> corners = {points_[a], points_[b], points_[c], points_[d]};
  points_ = corners;
  int32_t made[4];
  for (int f = 0; f < 4; ++f) {
    int32_t u = faces[f][0], v = faces[f][1], w = faces[f][2];
    if (cgal::orientation(points_[u], points_[v], points_[w], points_[faces[f][3]]) > 0)
      std::swap(v, w);
    made[f] = addFacet(u, v, w);
  }
  // Adjacency by matching each directed edge with its reverse.
  for (int f = 0; f < 4; ++f)
    for (int e = 0; e < 3; ++e) {
      const int32_t p = facets_[made[f]].v[e], q = facets_[made[f]].v[(e + 1) % 3];
      for (int g = 0; g < 4; ++g)
        for (int h = 0; h < 3; ++h)
          if (facets_[made[g]].v[h] == q && facets_[made[g]].v[(h + 1) % 3] == p)
            facets_[made[f]].adj[e] = made[g];
    }
  dimension_ = 3;
  insert(others);
  return true;
}

bool IncrementalHull::insert(const Eigen::Vector3d& p) {
  if (dimension_ < 3) {
    points_.push_back(p);
    return buildSimplex() || true;
  }

  // A facet that sees p, searched from the newest: points come in spatially coherent batches.
  int32_t start = -1;
  for (int32_t f = int32_t(facets_.size()) - 1; f >= 0; --f)
    if (facets_[f].alive && visible(facets_[f], p)) {
      start = f;
      break;
    }
  if (start < 0)
    return false; // inside or on the hull

  // The visible region is connected; its boundary is the horizon.
  if (++stamp_ == 0) {
    std::fill(visitStamp_.begin(), visitStamp_.end(), 0);
    stamp_ = 1;
  }
  std::vector<int32_t> stack{start}, seen{start};
  visitStamp_[start] = stamp_;
  visitVisible_[start] = 1;
  std::vector<std::pair<int32_t, int>> horizon; // (visible facet, edge)
  while (!stack.empty()) {
    const int32_t f = stack.back();
    stack.pop_back();
    for (int e = 0; e < 3; ++e) {
      const int32_t g = facets_[f].adj[e];
      if (visitStamp_[g] != stamp_) {
        visitStamp_[g] = stamp_;
        visitVisible_[g] = visible(facets_[g], p) ? 1 : 0;
        if (visitVisible_[g]) {
          stack.push_back(g);
          seen.push_back(g);
        }
      }
      if (!visitVisible_[g])
        horizon.emplace_back(f, e);
    }
  }

  const int32_t apex = int32_t(points_.size());
  points_.push_back(p);
  // One new facet per horizon edge a -> b: (a, b, apex), outward like the facet it replaces.
  std::vector<std::pair<int32_t, int32_t>> startsAt; // (a, new facet)
  startsAt.reserve(horizon.size());
  for (const auto& [f, e] : horizon) {
    const int32_t a = facets_[f].v[e], b = facets_[f].v[(e + 1) % 3];
    const int32_t outside = facets_[f].adj[e];
    const int32_t n = addFacet(a, b, apex);
    facets_[n].adj[0] = outside;
    for (int h = 0; h < 3; ++h)
      if (facets_[outside].adj[h] == f)
        facets_[outside].adj[h] = n;
    startsAt.emplace_back(a, n);
  }
  std::sort(startsAt.begin(), startsAt.end());
  for (const auto& [a, n] : startsAt) {
    // The edge b -> apex borders the new facet that starts at b.
    const int32_t b = facets_[n].v[1];
    const auto it =
        std::lower_bound(startsAt.begin(), startsAt.end(),
                         std::pair<int32_t, int32_t>(b, std::numeric_limits<int32_t>::min()));
    ACCRETE_ASSERT(it != startsAt.end() && it->first == b, "the horizon is a closed loop");
    facets_[n].adj[1] = it->second;
    facets_[it->second].adj[2] = n;
  }
  for (int32_t f : seen) {
    facets_[f].alive = false;
    --alive_;
  }
  if (int64_t(facets_.size()) > 4 * alive_ + 64)
    compact();
  return true;
}

void IncrementalHull::compact() {
  std::vector<int32_t> facetIndex(facets_.size(), -1), pointIndex(points_.size(), -1);
  std::vector<Facet> facets;
  std::vector<Eigen::Vector3d> points;
  facets.reserve(size_t(alive_));
  for (size_t f = 0; f < facets_.size(); ++f)
    if (facets_[f].alive) {
      facetIndex[f] = int32_t(facets.size());
      facets.push_back(facets_[f]);
    }
  for (Facet& f : facets) {
    for (int32_t& a : f.adj)
      a = facetIndex[size_t(a)];
    for (int32_t& v : f.v) {
      if (pointIndex[size_t(v)] < 0) {
        pointIndex[size_t(v)] = int32_t(points.size());
        points.push_back(points_[size_t(v)]);
      }
      v = pointIndex[size_t(v)];
    }
  }
  facets_ = std::move(facets);
  points_ = std::move(points);
  visitStamp_.assign(facets_.size(), 0);
  visitVisible_.assign(facets_.size(), 0);
  stamp_ = 0;
}

double IncrementalHull::signedDistance(const Eigen::Vector3d& p) const {
  double worst = -std::numeric_limits<double>::infinity();
  for (const Facet& f : facets_)
    if (f.alive)
      worst = std::max(worst, f.normal.dot(p) + f.offset);
  return worst;
}

bool IncrementalHull::isInside(const Eigen::Vector3d& p, double eps, int32_t& hint) const {
  if (dimension_ < 3)
    return false;
  if (hint >= 0 && hint < int32_t(facets_.size()) && facets_[size_t(hint)].alive &&
      facets_[size_t(hint)].normal.dot(p) + facets_[size_t(hint)].offset > -eps)
    return false;
  for (int32_t f = int32_t(facets_.size()) - 1; f >= 0; --f) {
    const Facet& facet = facets_[size_t(f)];
    if (facet.alive && facet.normal.dot(p) + facet.offset > -eps) {
      hint = f;
      return false;
    }
  }
  return true;
}

std::vector<Eigen::Vector3d> IncrementalHull::vertices() const {
  if (dimension_ < 3)
    return points_;
  std::vector<uint8_t> used(points_.size(), 0);
  for (const Facet& f : facets_)
    if (f.alive)
      for (int32_t v : f.v)
        used[size_t(v)] = 1;
  std::vector<Eigen::Vector3d> out;
  for (size_t v = 0; v < points_.size(); ++v)
    if (used[v])
      out.push_back(points_[v]);
  return out;
}

ConvexPolyhedron IncrementalHull::polyhedron() const {
  if (dimension_ < 3)
    return ConvexPolyhedron::hullOf(points_);
  std::vector<int32_t> index(points_.size(), -1);
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int32_t, 3>> triangles;
  for (const Facet& f : facets_) {
    if (!f.alive)
      continue;
    std::array<int32_t, 3> t;
    for (int c = 0; c < 3; ++c) {
      int32_t& i = index[size_t(f.v[c])];
      if (i < 0) {
        i = int32_t(vertices.size());
        vertices.push_back(points_[size_t(f.v[c])]);
      }
      t[c] = i;
    }
    triangles.push_back(t);
  }
  return ConvexPolyhedron::fromBoundary(3, std::move(vertices), std::move(triangles));
}

} // namespace accrete::core
