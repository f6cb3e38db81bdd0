#include "accrete/core/toolpaths.h"

#include "accrete/core/print_head.h"

#include "../cgal/geodesic.h"
#include "accrete/core/errors.h"
#include "accrete/core/geometry.h"
#include "accrete/core/head_turn.h"
#include "accrete/core/resources.h"
#include "accrete/core/triangle_bins.h"
#include "bead_index.h"
#include "printed_material.h"

#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <queue>
#include <set>
#include <tuple>
#include <unordered_map>

namespace accrete::core {

std::optional<GeodesicMethod> parseGeodesicMethod(const std::string& name) {
  if (name == "exact")
    return GeodesicMethod::Exact;
  if (name == "heat")
    return GeodesicMethod::Heat;
  return std::nullopt;
}

std::string toString(GeodesicMethod method) {
  return method == GeodesicMethod::Exact ? "exact" : "heat";
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCoverageRadius = 0.51; // of the path width: half of it and a little slack

double polylineLength(const std::vector<Eigen::Vector3d>& p, bool closed) {
  double length = 0.0;
  for (size_t i = 1; i < p.size(); ++i)
    length += (p[i] - p[i - 1]).norm();
  if (closed && p.size() > 2)
    length += (p.front() - p.back()).norm();
  return length;
}

struct DisjointSets {
  std::vector<int32_t> parent;
  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int32_t find(int32_t x) {
    while (parent[size_t(x)] != x) {
      parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
      x = parent[size_t(x)];
    }
    return x;
  }
  bool unite(int32_t a, int32_t b) {
    a = find(a);
    b = find(b);
    if (a == b)
      return false;
    parent[size_t(std::max(a, b))] = std::min(a, b); // the smaller index leads: deterministic
    return true;
  }
};

// Segments in cubic cells of `reach`: the segments within reach of a point are in its 27 cells.
class SegmentBins {
public:
  explicit SegmentBins(double reach) : cell_(reach) {}

  // `radius` (at most the reach): how far the segment covers, for covers().
  void insert(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) {
    const int32_t id = int32_t(segments_.size());
    segments_.push_back({a, b, radius});
    const Eigen::Vector3i c0 = cellOf(a.cwiseMin(b)), c1 = cellOf(a.cwiseMax(b));
    for (int z = c0.z(); z <= c1.z(); ++z)
      for (int y = c0.y(); y <= c1.y(); ++y)
        for (int x = c0.x(); x <= c1.x(); ++x)
          bins_[key({x, y, z})].push_back(id);
  }
  void insertPolyline(const std::vector<Eigen::Vector3d>& p, double radius) {
    for (size_t i = 0; i + 1 < p.size(); ++i)
      insert(p[i], p[i + 1], radius);
  }
  bool empty() const { return segments_.empty(); }

  // The distance to the nearest segment when it is within reach, else infinity.
  double distance(const Eigen::Vector3d& p) const {
    double best = cell_ * cell_;
    bool found = false;
    visit(p, [&](const Segment& s) {
      const double d = squaredDistanceToSegment(p, s.a, s.b);
      if (d <= best) {
        best = d;
        found = true;
      }
      return false;
    });
    return found ? std::sqrt(best) : std::numeric_limits<double>::infinity();
  }
  // Whether one segment covers the whole triangle: its corners within its radius (the region
  // within a radius of a segment is convex). Looks near the centroid only, so it may miss.
  bool coversTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      const Eigen::Vector3d& c) const {
    return visit((a + b + c) / 3.0, [&](const Segment& s) {
      const double r2 = s.radius * s.radius;
      return squaredDistanceToSegment(a, s.a, s.b) <= r2 &&
             squaredDistanceToSegment(b, s.a, s.b) <= r2 &&
             squaredDistanceToSegment(c, s.a, s.b) <= r2;
    });
  }
  // Whether a segment covers p (is within its own radius).
  bool covers(const Eigen::Vector3d& p) const {
    return visit(p, [&](const Segment& s) {
      return squaredDistanceToSegment(p, s.a, s.b) <= s.radius * s.radius;
    });
  }

private:
  struct Segment {
    Eigen::Vector3d a, b;
    double radius;
  };
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  static int64_t key(const Eigen::Vector3i& c) { return cellKey(c); }
  // Calls f on the segments near p until it returns true; whether it did.
  template <class F>
  bool visit(const Eigen::Vector3d& p, F&& f) const {
    const Eigen::Vector3i pc = cellOf(p);
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
          const auto it = bins_.find(key(pc + Eigen::Vector3i(x, y, z)));
          if (it == bins_.end())
            continue;
          for (int32_t id : it->second)
            if (f(segments_[size_t(id)]))
              return true;
        }
    return false;
  }

  double cell_;
  std::vector<Segment> segments_;
  std::unordered_map<int64_t, std::vector<int32_t>> bins_;
};

// An undirected mesh edge as one key.
uint64_t edgeKey(int32_t u, int32_t v) {
  return (uint64_t(uint32_t(std::min(u, v))) << 32) | uint32_t(std::max(u, v));
}

// Three passes of (1/4, 1/2, 1/4) over a polyline's interior points, its ends kept: points that
// zigzag about a line (triangle centroids, edge crossings) settle onto it.
void smoothInterior(std::vector<Eigen::Vector3d>& p) {
  for (int pass = 0; pass < 3 && p.size() > 2; ++pass) {
    std::vector<Eigen::Vector3d> smooth = p;
    for (size_t i = 1; i + 1 < p.size(); ++i)
      smooth[i] = 0.25 * p[i - 1] + 0.5 * p[i] + 0.25 * p[i + 1];
    p = std::move(smooth);
  }
}

// A contour with the vertex on its higher side at its first crossing: which superlevel
// component it bounds.
struct SeededContour {
  Contour contour;
  int32_t inside = -1;
};

std::vector<SeededContour> seededContours(const TriangleMesh& mesh,
                                          const std::vector<double>& field, double level) {
  auto above = [&](int32_t v) {
    const double f = field[size_t(v)];
    return std::isfinite(f) && f >= level;
  };
  std::unordered_map<uint64_t, int32_t> pointOfEdge;
  std::vector<Eigen::Vector3d> points;
  std::vector<int32_t> insideOf; // per point: its edge's vertex above the level
  auto crossing = [&](int32_t u, int32_t v) {
    const auto [it, added] = pointOfEdge.try_emplace(edgeKey(u, v), int32_t(points.size()));
    if (added) {
      const double fu = field[size_t(u)], fv = field[size_t(v)];
      double t = 0.5;
      if (std::isfinite(fu) && std::isfinite(fv) && fv != fu)
        t = std::clamp((level - fu) / (fv - fu), 0.0, 1.0);
      points.push_back(mesh.vertices[size_t(u)] +
                       t * (mesh.vertices[size_t(v)] - mesh.vertices[size_t(u)]));
      insideOf.push_back(above(u) ? u : v);
    }
    return it->second;
  };
  std::vector<int32_t> next, incoming;
  for (const auto& t : mesh.triangles) {
    const bool a[3] = {above(t[0]), above(t[1]), above(t[2])};
    if (a[0] == a[1] && a[1] == a[2])
      continue;
    int32_t from = -1, to = -1;
    for (int e = 0; e < 3; ++e) {
      const int f = (e + 1) % 3;
      if (a[e] && !a[f])
        from = crossing(t[e], t[f]);
      else if (!a[e] && a[f])
        to = crossing(t[e], t[f]);
    }
    next.resize(points.size(), -1);
    incoming.resize(points.size(), 0);
    // Higher values on the left of from -> to (seen from the front of the triangle).
    next[size_t(from)] = to;
    ++incoming[size_t(to)];
  }
  next.resize(points.size(), -1);
  incoming.resize(points.size(), 0);
  std::vector<uint8_t> used(points.size(), 0);
  std::vector<SeededContour> out;
  auto walk = [&](int32_t start) {
    SeededContour c;
    c.inside = insideOf[size_t(start)];
    int32_t p = start;
    while (p >= 0 && !used[size_t(p)]) {
      used[size_t(p)] = 1;
      c.contour.points.push_back(points[size_t(p)]);
      p = next[size_t(p)];
    }
    c.contour.closed = p == start;
    out.push_back(std::move(c));
  };
  for (size_t p = 0; p < points.size(); ++p) // open chains from their first point
    if (!used[p] && incoming[p] == 0 && next[p] >= 0)
      walk(int32_t(p));
  for (size_t p = 0; p < points.size(); ++p)
    if (!used[p] && next[p] >= 0)
      walk(int32_t(p));
  return out;
}

// A closed polyline resampled every `spacing` (at least three points when long enough).
std::vector<Eigen::Vector3d> resampleClosed(const std::vector<Eigen::Vector3d>& p, double spacing) {
  if (p.size() < 3)
    return p;
  std::vector<Eigen::Vector3d> ring = p;
  ring.push_back(p.front());
  std::vector<Eigen::Vector3d> open = resample(ring, spacing);
  if (open.size() > 1)
    open.pop_back(); // the copy of the first point
  return open;
}

// The spiral's skeleton for one region: its contours (loops) and the tree that joins them.
struct SpiralTree {
  struct Loop {
    std::vector<Eigen::Vector3d> points; // closed, resampled
    int32_t level = 0;
  };
  struct Link {
    int32_t other = -1;
    int32_t at = 0; // index on this loop nearest to the other loop
  };
  std::vector<Loop> loops;
  std::vector<std::vector<Link>> links; // per loop, the tree's edges
  // Regions with no contour (slivers whose every vertex is on the boundary): passes along
  // their triangles' centroids instead.
  std::vector<std::vector<Eigen::Vector3d>> spines;
  std::vector<GapPass> gaps; // along the medial axis where the loops and spines leave it bare
  int32_t spots = 0;         // of them, the last: through the bare spots left after that
  int32_t gap = 1;           // points between entry and exit: one width
  bool dot = false;          // its one pass is a dot (dotSpine)
};

// The closest pair of points of two loops (indices), and their distance.
std::tuple<double, int32_t, int32_t> closestPair(const std::vector<Eigen::Vector3d>& a,
                                                 const std::vector<Eigen::Vector3d>& b) {
  double best = std::numeric_limits<double>::infinity();
  int32_t ia = 0, ib = 0;
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) {
      const double d = (a[i] - b[j]).squaredNorm();
      if (d < best) {
        best = d;
        ia = int32_t(i);
        ib = int32_t(j);
      }
    }
  return {std::sqrt(best), ia, ib};
}

// Passes along a sliver: its triangles' centroids, each followed by the nearest one not yet
// taken, broken where that is more than a width away (the pieces shorter than a quarter width
// are dots and left out).
std::vector<std::vector<Eigen::Vector3d>> sliverSpines(const TriangleMesh& region, double width) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  if (region.triangles.empty() || region.triangles.size() > 4000 ||
      region.area() < 0.25 * width * width)
    return out;
  std::vector<Eigen::Vector3d> centroids;
  for (const auto& t : region.triangles)
    centroids.push_back((region.vertices[size_t(t[0])] + region.vertices[size_t(t[1])] +
                         region.vertices[size_t(t[2])]) /
                        3.0);
  // Start at an end: the centroid farthest from the first one.
  size_t current = 0;
  for (size_t i = 1; i < centroids.size(); ++i)
    if ((centroids[i] - centroids[0]).squaredNorm() >
        (centroids[current] - centroids[0]).squaredNorm())
      current = i;
  std::vector<uint8_t> taken(centroids.size(), 0);
  std::vector<Eigen::Vector3d> piece;
  for (size_t count = 0; count < centroids.size(); ++count) {
    taken[current] = 1;
    piece.push_back(centroids[current]);
    size_t next = centroids.size();
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < centroids.size(); ++i)
      if (!taken[i] && (centroids[i] - centroids[current]).squaredNorm() < best) {
        best = (centroids[i] - centroids[current]).squaredNorm();
        next = i;
      }
    if (next == centroids.size() || best > width * width) {
      smoothInterior(piece); // neighbouring centroids zigzag across the sliver
      if (piece.size() >= 2 && polylineLength(piece, false) >= 0.25 * width)
        out.push_back(std::move(piece));
      piece.clear();
    }
    if (next == centroids.size())
      break;
    current = next;
  }
  return out;
}

// The pass of a region too small for any other (under a quarter of a bead's square, as where a
// layer crosses a thin column of skin voxels): one short bead through its centre of area, along
// its longest extent, as long as the region's area is wide, so that it deposits the region's own
// volume. What is printed over the region rests on it; a column of such regions, left bare, would
// leave the layers above it standing on nothing. Empty for a region with next to no area.
std::vector<Eigen::Vector3d> dotSpine(const TriangleMesh& region, double width) {
  constexpr double kLeastArea = 0.03; // in bead squares
  // Each triangle's area and centroid, and the region's.
  std::vector<std::pair<double, Eigen::Vector3d>> parts;
  parts.reserve(region.triangles.size());
  double area = 0.0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& t : region.triangles) {
    const Eigen::Vector3d& a = region.vertices[size_t(t[0])];
    const Eigen::Vector3d& b = region.vertices[size_t(t[1])];
    const Eigen::Vector3d& c = region.vertices[size_t(t[2])];
    const double part = 0.5 * (b - a).cross(c - a).norm();
    area += part;
    centre += part * (a + b + c) / 3.0;
    parts.emplace_back(part, (a + b + c) / 3.0);
  }
  if (!(area >= kLeastArea * width * width))
    return {};
  centre /= area;
  // The region's second moment of area about its centre (each triangle's about its centroid,
  // A/12 times the sum over its corners, moved to the centre): its longest axis.
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  for (size_t t = 0; t < region.triangles.size(); ++t) {
    const auto& [part, g] = parts[t];
    Eigen::Matrix3d own = Eigen::Matrix3d::Zero();
    for (int32_t v : region.triangles[t]) {
      const Eigen::Vector3d d = region.vertices[size_t(v)] - g;
      own += d * d.transpose();
    }
    spread += part * (own / 12.0 + (g - centre) * (g - centre).transpose());
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes(spread);
  Eigen::Vector3d along = axes.eigenvectors().col(2);
  if (!along.allFinite() || along.squaredNorm() < 0.5)
    along = Eigen::Vector3d::UnitX();
  // Each end on the region itself (its centre of area may lie off a curved one).
  auto onRegion = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3d best = p;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& t : region.triangles) {
      const Eigen::Vector3d q =
          closestPointOnTriangle(p, region.vertices[size_t(t[0])], region.vertices[size_t(t[1])],
                                 region.vertices[size_t(t[2])]);
      if (const double d = (q - p).squaredNorm(); d < nearest) {
        nearest = d;
        best = q;
      }
    }
    return best;
  };
  const double half = 0.5 * area / width;
  return {onRegion(centre - half * along), onRegion(centre + half * along)};
}

SpiralTree buildSpiralTree(const TriangleMesh& region, const std::vector<double>& distance,
                           double width, bool fillSpots) {
  SpiralTree tree;
  const double step = 0.25 * width;
  tree.gap = 4;
  double deepest = 0.0;
  for (double d : distance)
    if (std::isfinite(d))
      deepest = std::max(deepest, d);
  // The first pass half a width in and, a width or a little less apart, the last half a width
  // short of the deepest point, so that no strip is left along the deepest medial axis.
  std::vector<double> levels;
  if (deepest > width) {
    const int gaps = int(std::ceil((deepest - width) / width - 1e-9));
    const double spacing = gaps > 0 ? (deepest - width) / gaps : 0.0;
    for (int k = 0; k <= gaps; ++k)
      levels.push_back(0.5 * width + k * spacing);
  } else if (deepest > 0.5 * width) {
    levels.push_back(0.5 * width);
  } else if (deepest > 0.0) {
    levels.push_back(0.5 * deepest); // thinner than a path: one pass along its middle
  }

  // Per level: the superlevel set's components (vertices joined by edges), its loops.
  const size_t nv = region.vertices.size();
  std::vector<std::vector<int32_t>> component(levels.size());
  std::vector<std::vector<int32_t>> loopComponent(levels.size());
  std::vector<std::vector<int32_t>> loopsAt(levels.size());
  for (size_t k = 0; k < levels.size(); ++k) {
    DisjointSets sets(nv);
    auto in = [&](int32_t v) {
      return std::isfinite(distance[size_t(v)]) && distance[size_t(v)] >= levels[k];
    };
    for (const auto& t : region.triangles)
      for (int e = 0; e < 3; ++e)
        if (in(t[e]) && in(t[(e + 1) % 3]))
          sets.unite(t[e], t[(e + 1) % 3]);
    component[k].resize(nv);
    for (size_t v = 0; v < nv; ++v)
      component[k][v] = sets.find(int32_t(v));
    for (SeededContour& c : seededContours(region, distance, levels[k])) {
      if (c.contour.length() < step)
        continue; // a point, not a pass
      SpiralTree::Loop loop;
      loop.points = resampleClosed(c.contour.points, step);
      if (loop.points.size() < 2)
        continue;
      loop.level = int32_t(k);
      loopsAt[k].push_back(int32_t(tree.loops.size()));
      loopComponent[k].push_back(component[k][size_t(c.inside)]);
      tree.loops.push_back(std::move(loop));
    }
  }

  // Candidate joins: loops of one component, and loops of a component with those of the
  // component around it one level out. The tree is their minimum spanning tree.
  struct Candidate {
    double distance;
    int32_t a, b, atA, atB;
  };
  std::vector<Candidate> candidates;
  auto consider = [&](int32_t a, int32_t b) {
    const auto [d, ia, ib] =
        closestPair(tree.loops[size_t(a)].points, tree.loops[size_t(b)].points);
    candidates.push_back({d, a, b, ia, ib});
  };
  for (size_t k = 0; k < levels.size(); ++k)
    for (size_t i = 0; i < loopsAt[k].size(); ++i) {
      for (size_t j = i + 1; j < loopsAt[k].size(); ++j)
        if (loopComponent[k][i] == loopComponent[k][j])
          consider(loopsAt[k][i], loopsAt[k][j]);
      if (k == 0)
        continue;
      // The component one level out that holds this loop's component.
      const int32_t outer = component[k - 1][size_t(loopComponent[k][i])];
      for (size_t j = 0; j < loopsAt[k - 1].size(); ++j)
        if (component[k - 1][size_t(loopComponent[k - 1][j])] == outer)
          consider(loopsAt[k][i], loopsAt[k - 1][j]);
    }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return std::tie(x.distance, x.a, x.b) < std::tie(y.distance, y.a, y.b);
  });
  DisjointSets joined(tree.loops.size());
  tree.links.resize(tree.loops.size());
  for (const Candidate& c : candidates)
    if (joined.unite(c.a, c.b)) {
      tree.links[size_t(c.a)].push_back({c.b, c.atA});
      tree.links[size_t(c.b)].push_back({c.a, c.atB});
    }
  if (tree.loops.empty())
    tree.spines = sliverSpines(region, width);
  std::vector<std::vector<Eigen::Vector3d>> printed = tree.spines;
  for (const SpiralTree::Loop& loop : tree.loops) {
    printed.push_back(loop.points);
    printed.back().push_back(loop.points.front());
  }
  tree.gaps = gapFillPasses(region, distance, printed, width);
  if (tree.loops.empty() && tree.spines.empty() && tree.gaps.empty())
    if (std::vector<Eigen::Vector3d> dot = dotSpine(region, width); dot.size() == 2) {
      tree.spines.push_back(std::move(dot));
      tree.dot = true;
    }
  if (fillSpots) {
    std::vector<std::vector<double>> flows(printed.size()); // empty: full width
    for (const GapPass& g : tree.gaps) {
      printed.push_back(g.points);
      flows.push_back(g.flow);
    }
    for (GapPass& g : bareSpotPasses(region, printed, flows, width)) {
      g.bareSpot = true;
      tree.gaps.push_back(std::move(g));
      ++tree.spots;
    }
  }
  return tree;
}

int32_t wrap(int64_t i, size_t n) {
  const int64_t m = int64_t(n);
  return int32_t(((i % m) + m) % m);
}

int32_t nearestIndex(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& p) {
  int32_t best = 0;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < points.size(); ++i) {
    const double d = (points[i] - p).squaredNorm();
    if (d < bestDistance) {
      bestDistance = d;
      best = int32_t(i);
    }
  }
  return best;
}

// Walks loop `a` from `entry` in direction `dir` and, where it passes a child in the tree,
// goes into the child's spiral and comes back out one width further on (§5.1's connection).
void emitSpiral(const SpiralTree& tree, int32_t a, int32_t entry, int dir, int32_t parent,
                std::vector<Eigen::Vector3d>& out) {
  const std::vector<Eigen::Vector3d>& p = tree.loops[size_t(a)].points;
  const size_t n = p.size();
  const int32_t gap = n >= size_t(2 * tree.gap + 2) ? tree.gap : 1;
  const int32_t steps = int32_t(n) - gap + 1;       // the path leaves a gap before its start
  std::vector<std::pair<int32_t, int32_t>> splices; // (step, child)
  for (const SpiralTree::Link& link : tree.links[size_t(a)]) {
    if (link.other == parent)
      continue;
    int32_t step = wrap(int64_t(link.at - entry) * dir, n);
    step = std::clamp(step, 0, std::max(0, steps - 1 - gap));
    splices.emplace_back(step, link.other);
  }
  std::sort(splices.begin(), splices.end());
  for (size_t j = 1; j < splices.size(); ++j) // a width between consecutive splices
    if (splices[j].first < splices[j - 1].first + gap &&
        splices[j - 1].first + gap <= steps - 1 - gap)
      splices[j].first = splices[j - 1].first + gap;
  std::sort(splices.begin(), splices.end());
  size_t j = 0;
  for (int32_t m = 0; m < steps;) {
    const int32_t i = wrap(entry + int64_t(m) * dir, n);
    out.push_back(p[size_t(i)]);
    if (j < splices.size() && splices[j].first <= m) {
      for (; j < splices.size() && splices[j].first <= m; ++j) {
        const int32_t child = splices[j].second;
        const std::vector<Eigen::Vector3d>& c = tree.loops[size_t(child)].points;
        const int32_t ce = nearestIndex(c, p[size_t(i)]);
        const Eigen::Vector3d ta = p[size_t(wrap(i + 1, n))] - p[size_t(wrap(i - 1, n))];
        const Eigen::Vector3d tc =
            c[size_t(wrap(ce + 1, c.size()))] - c[size_t(wrap(ce - 1, c.size()))];
        // The child's last point must come out on the side the walk goes on to.
        const int childDir = ta.dot(tc) > 0.0 ? -dir : dir;
        emitSpiral(tree, child, ce, childDir, a, out);
      }
      m += gap;
      continue;
    }
    ++m;
  }
}

struct Emitted {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> flow; // empty: full width
  PassKind kind = PassKind::Spiral;
};

// One path per tree of the spanning forest, nearest to `at` first, each entered at its
// outermost loop where that is nearest to `at`, then the gap fills, nearest first; `at` ends
// at the last path's end.
std::vector<Emitted> emitSpirals(const SpiralTree& tree, Eigen::Vector3d& at) {
  std::vector<Emitted> paths;
  for (const std::vector<Eigen::Vector3d>& spine : tree.spines) {
    // From the end nearer to where the head is.
    std::vector<Eigen::Vector3d> path = spine;
    if ((path.back() - at).squaredNorm() < (path.front() - at).squaredNorm())
      std::reverse(path.begin(), path.end());
    at = path.back();
    paths.push_back({std::move(path), {}, PassKind::Sliver});
  }
  DisjointSets forest(tree.loops.size());
  for (size_t a = 0; a < tree.loops.size(); ++a)
    for (const SpiralTree::Link& link : tree.links[a])
      forest.unite(int32_t(a), link.other);
  std::vector<int32_t> outermostLevel(tree.loops.size(), std::numeric_limits<int32_t>::max());
  for (size_t a = 0; a < tree.loops.size(); ++a) {
    int32_t& level = outermostLevel[size_t(forest.find(int32_t(a)))];
    level = std::min(level, tree.loops[a].level);
  }
  std::vector<uint8_t> finished(tree.loops.size(), 0);
  while (true) {
    int32_t root = -1, entry = 0;
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t a = 0; a < tree.loops.size(); ++a) {
      const int32_t f = forest.find(int32_t(a));
      if (finished[size_t(f)] || tree.loops[a].level != outermostLevel[size_t(f)])
        continue;
      const int32_t i = nearestIndex(tree.loops[a].points, at);
      const double d = (tree.loops[a].points[size_t(i)] - at).squaredNorm();
      if (root < 0 || d < nearest) {
        nearest = d;
        root = int32_t(a);
        entry = i;
      }
    }
    if (root < 0)
      break;
    finished[size_t(forest.find(root))] = 1;
    std::vector<Eigen::Vector3d> path;
    emitSpiral(tree, root, entry, 1, -1, path);
    if (path.size() >= 2) {
      at = path.back();
      paths.push_back({std::move(path), {}, PassKind::Spiral});
    }
  }
  return paths;
}

// The gap fills after the spirals, nearest first from `at`.
void appendGapFills(const std::vector<GapPass>& gaps, Eigen::Vector3d& at,
                    std::vector<Emitted>& paths) {
  std::vector<uint8_t> filled(gaps.size(), 0);
  for (size_t count = 0; count < gaps.size(); ++count) {
    size_t pick = 0;
    bool reversed = false;
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t g = 0; g < gaps.size(); ++g) {
      if (filled[g])
        continue;
      const double front = (gaps[g].points.front() - at).squaredNorm();
      const double back = (gaps[g].points.back() - at).squaredNorm();
      if (std::min(front, back) < nearest) {
        nearest = std::min(front, back);
        pick = g;
        reversed = back < front;
      }
    }
    filled[pick] = 1;
    Emitted pass{gaps[pick].points, gaps[pick].flow,
                 gaps[pick].bareSpot ? PassKind::BareSpot : PassKind::GapFill};
    if (reversed) {
      std::reverse(pass.points.begin(), pass.points.end());
      std::reverse(pass.flow.begin(), pass.flow.end());
    }
    at = pass.points.back();
    paths.push_back(std::move(pass));
  }
}

// The triangles of one region, welded where vertices coincide (dual contouring and the
// surfaces' split pinches leave copies that the shortest-path tree cannot take) and without
// the triangles that collapse to an edge. Flat slivers stay: leaving them out would open slits
// that the distance field would take for boundary.
TriangleMesh regionMesh(const WorkingSurface& layer, int32_t region) {
  TriangleMesh out;
  std::map<std::tuple<double, double, double>, int32_t> index;
  for (size_t t = 0; t < layer.mesh.triangles.size(); ++t) {
    if (layer.region[t] != region)
      continue;
    std::array<int32_t, 3> tri;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d& p = layer.mesh.vertices[size_t(layer.mesh.triangles[t][c])];
      const auto [it, added] =
          index.try_emplace(std::make_tuple(p.x(), p.y(), p.z()), int32_t(out.vertices.size()));
      if (added)
        out.vertices.push_back(p);
      tri[c] = it->second;
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0])
      continue;
    out.triangles.push_back(tri);
  }
  return out;
}

// The print head's sample points in its own frame (x, y across, z along the axis from the tip).
std::vector<Eigen::Vector3d> headSamples(const NozzleModel& nozzle, double clearance, double w) {
  std::vector<Eigen::Vector3d> s;
  const double tanHalf = std::tan(nozzle.coneHalfAngleDeg * kPi / 180.0);
  const double axial = 0.5 * w;
  for (double z = clearance; z <= nozzle.coneLength + 1e-9; z += axial) {
    const double r = z * tanHalf;
    const int around = std::max(1, int(std::ceil(2.0 * kPi * r / axial)));
    s.emplace_back(0.0, 0.0, z);
    for (int k = 0; k < around && r > 0.0; ++k) {
      const double phi = 2.0 * kPi * k / around;
      s.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    }
  }
  // The block, as a cylinder around the axis: its bottom disc and its side, every 2 w.
  const double radius = 0.5 * std::sqrt(2.0) * nozzle.blockWidth, spacing = 2.0 * w;
  const double bottom = nozzle.coneLength;
  for (double r = spacing; r <= radius + 1e-9; r += spacing) {
    const int around = std::max(1, int(std::ceil(2.0 * kPi * r / spacing)));
    for (int k = 0; k < around; ++k) {
      const double phi = 2.0 * kPi * k / around;
      s.emplace_back(r * std::cos(phi), r * std::sin(phi), bottom);
    }
  }
  const int around = std::max(1, int(std::ceil(2.0 * kPi * radius / spacing)));
  for (double z = bottom + spacing; z <= bottom + nozzle.blockHeight + 1e-9; z += spacing)
    for (int k = 0; k < around; ++k) {
      const double phi = 2.0 * kPi * k / around;
      s.emplace_back(radius * std::cos(phi), radius * std::sin(phi), z);
    }
  return s;
}

// The least tilt of t that `accept` takes, still about t: 5 degree steps to 45 (12 azimuths),
// then 10 degree steps to `maxTiltDeg` (24 azimuths); none when it takes none.
template <class Accept>
std::optional<Eigen::Vector3d> leastTilt(const Eigen::Vector3d& t, int maxTiltDeg,
                                         const Accept& accept) {
  const Eigen::Vector3d u = t.unitOrthogonal(), v = t.cross(u);
  for (int tilt = 5; tilt <= maxTiltDeg; tilt += tilt < 45 ? 5 : 10) {
    const int around = tilt <= 45 ? 12 : 24;
    for (int k = 0; k < around; ++k) {
      const double phi = 2.0 * kPi * k / around, theta = tilt * kPi / 180.0;
      const Eigen::Vector3d c =
          (std::cos(theta) * t + std::sin(theta) * (std::cos(phi) * u + std::sin(phi) * v))
              .normalized();
      if (accept(c))
        return c;
    }
  }
  return std::nullopt;
}

// Whether the head at q along t meets a voxel grown below `limit` (the material printed before
// the layer).
class HeadCheck {
public:
  HeadCheck(const VoxelGrid& grid, const GrowingField& growing, const NozzleModel& nozzle,
            double clearance)
      : grid_(grid), growing_(growing), samples_(headSamples(nozzle, clearance, grid.width)) {}

  bool collides(const Eigen::Vector3d& q, const Eigen::Vector3d& t, double limit) const {
    const Eigen::Vector3d u = t.unitOrthogonal(), v = t.cross(u);
    for (const Eigen::Vector3d& s : samples_) {
      const Eigen::Vector3d p = q + s.x() * u + s.y() * v + s.z() * t;
      const Eigen::Vector3d c = ((p - grid_.origin) / grid_.width).array().floor().matrix();
      const int32_t voxel = grid_.voxelAt(c.cast<int>());
      if (voxel < 0)
        continue;
      const int32_t g = growing_.layer[size_t(voxel)];
      if (g > 0 && double(g) < limit)
        return true;
    }
    return false;
  }

private:
  const VoxelGrid& grid_;
  const GrowingField& growing_;
  std::vector<Eigen::Vector3d> samples_;
};

} // namespace

int32_t bridgeSmallHoles(TriangleMesh& mesh, double perimeter) {
  std::unordered_map<uint64_t, int32_t> directed; // u -> v of every triangle, counted
  auto key = [](int32_t u, int32_t v) { return (uint64_t(uint32_t(u)) << 32) | uint32_t(v); };
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e)
      ++directed[key(t[e], t[(e + 1) % 3])];
  // Boundary edges in the triangles' direction, from each vertex.
  std::unordered_map<int32_t, std::vector<int32_t>> outgoing;
  std::vector<std::pair<int32_t, int32_t>> edges;
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      const int32_t u = t[e], v = t[(e + 1) % 3];
      if (!directed.count(key(v, u)) && directed[key(u, v)] == 1) { // manifold boundary only
        outgoing[u].push_back(v);
        edges.emplace_back(u, v);
      }
    }
  std::sort(edges.begin(), edges.end());
  std::unordered_map<uint64_t, uint8_t> walked;
  std::vector<std::vector<int32_t>> loops;
  std::vector<double> lengths;
  for (const auto& [u0, v0] : edges) {
    if (walked[key(u0, v0)])
      continue;
    std::vector<int32_t> loop{u0};
    double length = 0.0;
    int32_t u = u0, v = v0;
    bool closed = false;
    while (true) {
      walked[key(u, v)] = 1;
      length += (mesh.vertices[size_t(v)] - mesh.vertices[size_t(u)]).norm();
      if (v == u0) {
        closed = true;
        break;
      }
      loop.push_back(v);
      int32_t next = -1;
      for (int32_t w : outgoing[v])
        if (!walked[key(v, w)]) {
          next = w;
          break;
        }
      if (next < 0 || loop.size() > mesh.vertices.size())
        break;
      u = v;
      v = next;
    }
    if (closed && loop.size() >= 3) {
      loops.push_back(std::move(loop));
      lengths.push_back(length);
    }
  }
  if (loops.size() < 2)
    return 0;
  const size_t outline = size_t(std::max_element(lengths.begin(), lengths.end()) - lengths.begin());
  int32_t bridged = 0;
  for (size_t k = 0; k < loops.size(); ++k) {
    if (k == outline || lengths[k] >= perimeter)
      continue;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int32_t v : loops[k])
      centre += mesh.vertices[size_t(v)];
    const int32_t c = int32_t(mesh.vertices.size());
    mesh.vertices.push_back(centre / double(loops[k].size()));
    for (size_t i = 0; i < loops[k].size(); ++i) // the boundary edge u -> v, walked v -> u
      mesh.triangles.push_back({loops[k][(i + 1) % loops[k].size()], loops[k][i], c});
    ++bridged;
  }
  return bridged;
}

std::vector<GapPass> bareSpotPasses(const TriangleMesh& region,
                                    const std::vector<std::vector<Eigen::Vector3d>>& passes,
                                    const std::vector<std::vector<double>>& flows, double width) {
  std::vector<GapPass> out;
  SegmentBins printed(width);
  for (size_t l = 0; l < passes.size(); ++l)
    for (size_t i = 0; i + 1 < passes[l].size(); ++i) {
      const double flow = l < flows.size() && flows[l].size() == passes[l].size()
                              ? std::min(1.0, std::max(flows[l][i], flows[l][i + 1]))
                              : 1.0;
      printed.insert(passes[l][i], passes[l][i + 1], kCoverageRadius * width * flow);
    }
  const double spacing = 0.25 * width;
  std::vector<Eigen::Vector3d> bare;
  std::vector<double> weight; // the area each bare sample stands for
  for (const auto& t : region.triangles) {
    const Eigen::Vector3d& a = region.vertices[size_t(t[0])];
    const Eigen::Vector3d& b = region.vertices[size_t(t[1])];
    const Eigen::Vector3d& c = region.vertices[size_t(t[2])];
    if (printed.coversTriangle(a, b, c))
      continue;
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::clamp(int(std::ceil(longest / spacing)), 1, 64);
    const double area = 0.5 * (b - a).cross(c - a).norm() / double(n * n);
    // The centres of the n^2 triangles of a regular subdivision, up and down.
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j)
        for (int down = 0; down < 2 && (down == 0 || i + j + 1 < n); ++down) {
          const double u = (i + (down ? 2.0 : 1.0) / 3.0) / n,
                       v = (j + (down ? 2.0 : 1.0) / 3.0) / n;
          const Eigen::Vector3d p = a + u * (b - a) + v * (c - a);
          if (!printed.covers(p)) {
            bare.push_back(p);
            weight.push_back(area);
          }
        }
  }
  if (bare.empty())
    return out;
  // Neighbours: within 1.5 sample spacings (cells of that size, 27 around).
  const double link = 1.5 * spacing;
  auto cellOf = [&](const Eigen::Vector3d& p) -> Eigen::Vector3i {
    return (p / link).array().floor().cast<int>();
  };
  const auto key = cellKey;
  std::unordered_map<int64_t, std::vector<int32_t>> cells;
  for (size_t i = 0; i < bare.size(); ++i)
    cells[key(cellOf(bare[i]))].push_back(int32_t(i));
  DisjointSets groups(bare.size());
  for (size_t i = 0; i < bare.size(); ++i) {
    const Eigen::Vector3i c = cellOf(bare[i]);
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
          const auto it = cells.find(key(c + Eigen::Vector3i(x, y, z)));
          if (it == cells.end())
            continue;
          for (int32_t j : it->second)
            if (size_t(j) > i && (bare[size_t(j)] - bare[i]).squaredNorm() <= link * link)
              groups.unite(int32_t(i), j);
        }
  }
  std::map<int32_t, std::vector<int32_t>> members;
  for (size_t i = 0; i < bare.size(); ++i)
    members[groups.find(int32_t(i))].push_back(int32_t(i));
  for (const auto& [leader, group] : members) {
    double area = 0.0;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int32_t i : group) {
      area += weight[size_t(i)];
      centre += weight[size_t(i)] * bare[size_t(i)];
    }
    if (area < 0.5 * width * width)
      continue;
    centre /= area;
    Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
    for (int32_t i : group) {
      const Eigen::Vector3d d = bare[size_t(i)] - centre;
      spread += weight[size_t(i)] * d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes(spread);
    const Eigen::Vector3d along = axes.eigenvectors().col(2), across = axes.eigenvectors().col(1);
    double first = std::numeric_limits<double>::infinity(), last = -first;
    for (int32_t i : group) {
      const double t = (bare[size_t(i)] - centre).dot(along);
      first = std::min(first, t);
      last = std::max(last, t);
    }
    // Stations every half width along the group: the middle of its samples and their extent
    // across, which the bead fills (it reaches half a width past the ends on its own).
    const int stations = std::max(1, int(std::ceil((last - first) / (0.5 * width))));
    const double step = (last - first) / stations;
    std::vector<Eigen::Vector3d> sum(size_t(stations), Eigen::Vector3d::Zero());
    std::vector<double> mass(size_t(stations), 0.0), low(size_t(stations), 1e300),
        high(size_t(stations), -1e300);
    for (int32_t i : group) {
      const Eigen::Vector3d d = bare[size_t(i)] - centre;
      const size_t k =
          size_t(std::clamp(int((d.dot(along) - first) / std::max(step, 1e-12)), 0, stations - 1));
      sum[k] += weight[size_t(i)] * bare[size_t(i)];
      mass[k] += weight[size_t(i)];
      low[k] = std::min(low[k], d.dot(across));
      high[k] = std::max(high[k], d.dot(across));
    }
    GapPass pass;
    for (size_t k = 0; k < size_t(stations); ++k)
      if (mass[k] > 0.0) {
        pass.points.push_back(sum[k] / mass[k]);
        pass.flow.push_back(std::clamp((high[k] - low[k] + spacing) / width, 0.25, 1.0));
      }
    if (pass.points.size() == 1) { // a spot: half a width across it, along its longer side
      const Eigen::Vector3d p = pass.points.front();
      pass.points = {p - 0.25 * width * along, p + 0.25 * width * along};
      pass.flow.push_back(pass.flow.front());
    }
    out.push_back(std::move(pass));
  }
  return out;
}

double Toolpath::length() const {
  return polylineLength(points, false);
}

namespace {

// The beads of the tool-paths, their settled widths and the room each has (layBeads).
struct LaidBeads {
  struct Segment {
    int32_t path, point;
    int32_t layerBegin, layerEnd; // rows of its layer
  };
  std::vector<Bead> beads;
  std::vector<Segment> segments;
  std::vector<int32_t> pathLayerBegin;     // per path: the first row of its layer
  std::vector<std::array<double, 2>> free; // per bead: the room left on either side, settled
};

// A bead thinner than this hardly leaves the nozzle, one thicker than this is no bead.
constexpr double kThinnestBead = 0.02, kThickestBead = 2.0; // of a layer height
constexpr double kNarrowestBead = 0.05;                     // of a path width

LaidBeads settleWidths(const Toolpaths& toolpaths, const std::vector<BoundaryEdge>& boundary) {
  const double w = toolpaths.pathWidth, h = toolpaths.layerHeight;
  // The widths are settled when no bead changes by more than kSettled of a path width in a
  // round; an alternating pattern (wide, narrow, wide across a run of passes) settles slowly.
  constexpr int kMaxRounds = 64;
  constexpr double kSettled = 1e-4;
  constexpr double kOverlap = 1.1;
  LaidBeads out;
  std::vector<Bead>& beads = out.beads;
  using Segment = LaidBeads::Segment;
  std::vector<Segment>& segments = out.segments;
  std::vector<int32_t>& pathLayerBegin = out.pathLayerBegin;
  pathLayerBegin.resize(toolpaths.paths.size());
  {
    int32_t row = 0;
    for (size_t n = 0; n < toolpaths.paths.size(); ++n) {
      const Toolpath& p = toolpaths.paths[n];
      pathLayerBegin[n] =
          n > 0 && toolpaths.paths[n - 1].layer == p.layer ? pathLayerBegin[n - 1] : row;
      double arc = 0.0;
      for (size_t i = 0; i < p.points.size(); ++i, ++row) {
        if (i == 0)
          continue;
        const Eigen::Vector3d d = p.points[i] - p.points[i - 1];
        const double length = d.norm();
        arc += length;
        if (!(length > 1e-9))
          continue;
        Bead b;
        b.top0 = p.points[i - 1];
        b.top1 = p.points[i];
        const Eigen::Vector3d u = d / length;
        const Eigen::Vector3d across =
            (p.directions[i - 1] + p.directions[i]).normalized().cross(u);
        b.across = across.norm() > 1e-6 ? across.normalized() : u.unitOrthogonal();
        // The rounds start from the path's flow: the narrowing the pass asked for, or the
        // widths an earlier settling left.
        const double stated = std::clamp(i < p.flow.size() ? p.flow[i] : 1.0, kNarrowestBead, 1.0);
        b.halfWidth = 0.5 * w * stated;
        b.radius = 0.5 * std::min(2.0 * b.halfWidth, h);
        b.axis0 = b.top0;
        b.axis1 = b.top1;
        b.time = row;
        b.layer = p.layer;
        b.path = int32_t(n);
        b.arc0 = float(arc - length);
        b.arc1 = float(arc);
        beads.push_back(b);
        segments.push_back({int32_t(n), int32_t(i), pathLayerBegin[n], 0});
      }
    }
    // Each layer's end row.
    int32_t end = row;
    for (size_t k = segments.size(); k-- > 0;) {
      const Toolpath& p = toolpaths.paths[size_t(segments[k].path)];
      if (k + 1 < segments.size() && toolpaths.paths[size_t(segments[k + 1].path)].layer != p.layer)
        end = segments[k + 1].layerBegin;
      segments[k].layerEnd = end;
    }
  }
  // The layers' boundaries: no room past them either.
  std::map<int32_t, int32_t> firstRow;
  for (size_t n = 0; n < toolpaths.paths.size(); ++n)
    firstRow.try_emplace(toolpaths.paths[n].layer, pathLayerBegin[n]);
  const BeadIndex walls = wallIndex(
      boundary,
      [&](int32_t layer) {
        const auto it = firstRow.find(layer);
        return it == firstRow.end() ? -1 : it->second;
      },
      std::max(1.0, 2.0 * w));
  // Which beads lie beside which depends on their segments alone: found once (their boxes
  // taken at full width, the widest they get), then the widths are iterated over those lists.
  struct Beside {
    int32_t bead;
    float distance;
    int32_t side;
  };
  std::vector<std::array<double, 2>> wallFree(beads.size(), {0.5 * w, 0.5 * w});
  std::vector<int64_t> besideStart(beads.size() + 1, 0);
  std::vector<Beside> beside;
  {
    std::vector<Bead> widest = beads;
    for (Bead& b : widest)
      b.halfWidth = b.radius = 0.5 * w;
    const BeadIndex index(std::move(widest), std::max(1.0, 2.0 * w));
    constexpr size_t kChunk = 4096;
    const size_t chunks = (beads.size() + kChunk - 1) / kChunk;
    std::vector<std::vector<Beside>> found(chunks);
    tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
      for (size_t k = c * kChunk; k < std::min(beads.size(), (c + 1) * kChunk); ++k) {
        const Segment& g = segments[k];
        const Toolpath& p = toolpaths.paths[size_t(g.path)];
        const Eigen::Vector3d t =
            (p.directions[size_t(g.point) - 1] + p.directions[size_t(g.point)]).normalized();
        const size_t before = found[c].size();
        visitBeside(
            index, beads[k], t, g.layerBegin, g.layerEnd, w,
            [&](const Bead& b, double d, int side) {
              found[c].push_back({int32_t(&b - index.beads().data()), float(d), int32_t(side)});
            });
        besideStart[k + 1] = int64_t(found[c].size() - before);
        visitBeside(walls, beads[k], t, g.layerBegin, g.layerEnd, w,
                    [&](const Bead& b, double d, int side) {
                      double& f = wallFree[k][size_t(side)];
                      f = roomBeside(f, d, b.halfWidth);
                    });
      }
    });
    for (size_t k = 0; k < beads.size(); ++k)
      besideStart[k + 1] += besideStart[k];
    beside.reserve(size_t(besideStart.back()));
    for (std::vector<Beside>& f : found)
      beside.insert(beside.end(), f.begin(), f.end());
  }
  // The room a bead has on either side, given every bead's half-width.
  const auto room = [&](size_t k, const std::vector<double>& half) {
    std::array<double, 2> free = wallFree[k];
    for (int64_t i = besideStart[k]; i < besideStart[k + 1]; ++i) {
      const Beside& b = beside[size_t(i)];
      double& f = free[size_t(b.side)];
      f = roomBeside(f, double(b.distance), half[size_t(b.bead)]);
    }
    return free;
  };
  std::vector<double> half(beads.size());
  for (size_t k = 0; k < beads.size(); ++k)
    half[k] = beads[k].halfWidth;
  for (int round = 0; round < kMaxRounds; ++round) {
    std::vector<double> next(beads.size());
    const double change = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, beads.size()), 0.0,
        [&](const tbb::blocked_range<size_t>& range, double most) {
          for (size_t k = range.begin(); k < range.end(); ++k) {
            const std::array<double, 2> free = room(k, half);
            // Halfway to what the neighbours leave (a bead between two narrowing ones would
            // otherwise swing between too wide and too narrow), a tenth more: round-sided
            // beads leave voids where they only touch.
            next[k] = 0.5 * (half[k] + 0.5 * w *
                                           std::clamp(kOverlap * (free[0] + free[1]) / w,
                                                      kNarrowestBead, 1.0));
            most = std::max(most, std::abs(next[k] - half[k]));
          }
          return most;
        },
        [](double a, double b) { return std::max(a, b); });
    half.swap(next);
    if (change < kSettled * w)
      break;
  }
  out.free.resize(beads.size());
  for (size_t k = 0; k < beads.size(); ++k) {
    beads[k].halfWidth = half[k];
    beads[k].radius = 0.5 * std::min(2.0 * half[k], h);
    out.free[k] = room(k, half);
  }
  return out;
}

// Moves each pass to the middle of the room its beads have (half the difference between the
// sides, along the bead's across direction; a sample takes the mean of its two beads' moves).
void centreInRoom(Toolpaths& toolpaths, const LaidBeads& laid) {
  std::vector<std::vector<Eigen::Vector3d>> move(toolpaths.paths.size());
  std::vector<std::vector<int>> count(toolpaths.paths.size());
  for (size_t n = 0; n < toolpaths.paths.size(); ++n) {
    move[n].assign(toolpaths.paths[n].points.size(), Eigen::Vector3d::Zero());
    count[n].assign(toolpaths.paths[n].points.size(), 0);
  }
  for (size_t k = 0; k < laid.beads.size(); ++k) {
    const Eigen::Vector3d shift = 0.5 * (laid.free[k][0] - laid.free[k][1]) * laid.beads[k].across;
    const size_t n = size_t(laid.segments[k].path), i = size_t(laid.segments[k].point);
    for (size_t at : {i - 1, i}) {
      move[n][at] += shift;
      ++count[n][at];
    }
  }
  for (size_t n = 0; n < toolpaths.paths.size(); ++n) {
    const size_t m = move[n].size();
    for (size_t i = 0; i < m; ++i)
      if (count[n][i] > 0)
        move[n][i] /= double(count[n][i]);
    for (size_t i = 0; i < m; ++i) {
      Eigen::Vector3d sum = 2.0 * move[n][i];
      double weight = 2.0;
      for (size_t j : {i - 1, i + 1})
        if (j < m) {
          sum += move[n][j];
          weight += 1.0;
        }
      toolpaths.paths[n].points[i] += sum / weight;
    }
  }
}

void setFlows(Toolpaths& toolpaths, const LaidBeads& laid) {
  for (Toolpath& p : toolpaths.paths)
    p.flow.resize(p.points.size(), 1.0);
  for (size_t k = 0; k < laid.beads.size(); ++k) {
    Toolpath& p = toolpaths.paths[size_t(laid.segments[k].path)];
    p.flow[size_t(laid.segments[k].point)] = 2.0 * laid.beads[k].halfWidth / toolpaths.pathWidth;
  }
}

// The beads as they will be laid, and the space each fills. Width: where a pass runs nearer
// to its neighbours than a path width (spiral rings on a curved surface, the joins between
// rings, gap fills beside them), the bead narrows to the width left beside them (freeWidth),
// each bead's width following its neighbours' (rounds until the widths settle: the neighbours
// narrow too), so that overlapping beads do not lay the overlap twice. The width a pass asks
// for (a gap fill's estimate of its gap) is only where the rounds start: what its neighbours
// leave is the space it fills, and a bead narrower than that leaves a void. Where the space
// beside a pass is wider on one side than the other (a pass squeezed against its neighbour
// on one side, free on the other), the pass moves to the middle of it, and the widths settle
// again: a bead laid off the middle of its space leaves the far side bare. Thickness
// (Toolpath::thickness): down to the top of the beads of the earlier layers (flat ribbons along
// their paths, as wide as they are laid) or the plate at `plateZ`: a bead rests on those beads, not
// on the surface they were laid on, and where the layer below has no bead the space reaches down to
// what it has.
void layBeads(Toolpaths& toolpaths, const std::vector<BoundaryEdge>& boundary, double plateZ) {
  const double w = toolpaths.pathWidth, h = toolpaths.layerHeight;
  LaidBeads laid = settleWidths(toolpaths, boundary);
  // Centred once, the widths settled again from where they were (the moves are a fraction of a
  // width, so who lies beside whom hardly changes).
  centreInRoom(toolpaths, laid);
  setFlows(toolpaths, laid);
  laid = settleWidths(toolpaths, boundary);
  setFlows(toolpaths, laid);
  const std::vector<int32_t>& pathLayerBegin = laid.pathLayerBegin;
  const BeadIndex index(std::move(laid.beads), std::max(1.0, 2.0 * w));
  tbb::parallel_for(size_t(0), toolpaths.paths.size(), [&](size_t n) {
    Toolpath& p = toolpaths.paths[n];
    p.thickness.resize(p.points.size());
    for (size_t i = 0; i < p.points.size(); ++i) {
      const Eigen::Vector3d& q = p.points[i];
      double best = std::max(0.0, q.z() - plateZ);
      index.search<true>(
          0, pathLayerBegin[n], [&](const NodeBox& box) { return box.box().exteriorDistance(q); },
          [&] { return best; }, [&](const Bead& b) { best = std::min(best, b.topDistance(q)); });
      p.thickness[i] = std::clamp(best, kThinnestBead * h, kThickestBead * h);
    }
  });
}

} // namespace

double Toolpath::extrusionInto(size_t i, double layerHeight) const {
  if (i == 0 || i >= points.size())
    return 0.0;
  const double narrowed = i < flow.size() ? flow[i] : 1.0;
  const double thick = i < thickness.size() && layerHeight > 0.0
                           ? 0.5 * (thickness[i - 1] + thickness[i]) / layerHeight
                           : 1.0;
  return (points[i] - points[i - 1]).norm() * narrowed * thick;
}

double Toolpath::extrusion(double layerHeight) const {
  double e = 0.0;
  for (size_t i = 1; i < points.size(); ++i)
    e += extrusionInto(i, layerHeight);
  return e;
}

const char* roleName(PassKind kind) {
  switch (kind) {
  case PassKind::Spiral:
    return "spiral";
  case PassKind::Sliver:
    return "sliver";
  case PassKind::GapFill:
    return "gap_fill";
  case PassKind::BareSpot:
    return "bare_spot";
  case PassKind::Support:
    return "support";
  }
  return "?";
}

std::optional<PassKind> parseRole(const std::string& name) {
  for (PassKind k : {PassKind::Spiral, PassKind::Sliver, PassKind::GapFill, PassKind::BareSpot,
                     PassKind::Support})
    if (name == roleName(k))
      return k;
  return std::nullopt;
}

double Contour::length() const {
  return polylineLength(points, closed);
}

std::vector<double> distancesFromBoundary(const TriangleMesh& surface, double spacing,
                                          GeodesicMethod method, bool* fellBack) {
  return cgal::distancesFromBoundary(surface, 0.25 * spacing, method == GeodesicMethod::Exact,
                                     fellBack);
}

std::vector<Contour> isoContours(const TriangleMesh& surface, const std::vector<double>& field,
                                 double level) {
  std::vector<Contour> out;
  for (SeededContour& c : seededContours(surface, field, level))
    out.push_back(std::move(c.contour));
  return out;
}

std::vector<Eigen::Vector3d> resample(const std::vector<Eigen::Vector3d>& polyline, double spacing,
                                      std::vector<double>* values, double tolerance) {
  if (polyline.size() < 2 || !(spacing > 0.0))
    return polyline;
  const bool carry = values && values->size() == polyline.size();
  std::vector<double> along(polyline.size(), 0.0); // arc length to each vertex
  for (size_t i = 1; i < polyline.size(); ++i)
    along[i] = along[i - 1] + (polyline[i] - polyline[i - 1]).norm();
  const double total = along.back();
  const int pieces = std::max(1, int(std::round(total / spacing)));
  const double step = total / pieces;
  std::vector<Eigen::Vector3d> out;
  std::vector<double> carried;
  auto value = [&](size_t i) { return carry ? (*values)[i] : 0.0; };
  // The vertices strictly between two samples that the chord between them misses by more than
  // the tolerance, farthest first (Douglas-Peucker): corners of the path stay where they are.
  auto keepCorners = [&](const Eigen::Vector3d& a, double va, size_t first, size_t last,
                         const Eigen::Vector3d& b, double vb, auto&& self) -> void {
    if (!(tolerance > 0.0) || first >= last)
      return;
    size_t far = first;
    double farthest = -1.0;
    for (size_t j = first; j < last; ++j) {
      const double d = squaredDistanceToSegment(polyline[j], a, b);
      if (d > farthest) {
        farthest = d;
        far = j;
      }
    }
    if (farthest <= tolerance * tolerance)
      return;
    self(a, va, first, far, polyline[far], value(far), self);
    out.push_back(polyline[far]);
    carried.push_back(value(far));
    self(polyline[far], value(far), far + 1, last, b, vb, self);
  };
  out.push_back(polyline.front());
  carried.push_back(value(0));
  size_t i = 1;     // the segment (i - 1, i) that holds the next sample
  size_t after = 1; // the first vertex beyond the previous sample
  for (int k = 1; k <= pieces; ++k) {
    const double target = k < pieces ? k * step : total;
    while (i + 1 < polyline.size() && along[i] < target)
      ++i;
    Eigen::Vector3d p = polyline.back();
    double v = value(polyline.size() - 1);
    size_t before = polyline.size() - 1; // the first vertex at or beyond this sample
    if (k < pieces) {
      const double segment = along[i] - along[i - 1];
      const double s =
          segment > 0.0 ? std::clamp((target - along[i - 1]) / segment, 0.0, 1.0) : 0.0;
      p = polyline[i - 1] + s * (polyline[i] - polyline[i - 1]);
      v = (1.0 - s) * value(i - 1) + s * value(i);
      before = i;
    }
    keepCorners(out.back(), carried.back(), after, before, p, v, keepCorners);
    out.push_back(p);
    carried.push_back(v);
    after = before;
  }
  if (carry)
    *values = std::move(carried);
  return out;
}

std::vector<std::vector<Eigen::Vector3d>> connectedSpirals(const TriangleMesh& region,
                                                           const std::vector<double>& distance,
                                                           double width,
                                                           const Eigen::Vector3d& start) {
  Eigen::Vector3d at = start;
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (Emitted& e : emitSpirals(buildSpiralTree(region, distance, width, false), at))
    if (e.kind != PassKind::GapFill && e.kind != PassKind::BareSpot)
      out.push_back(std::move(e.points));
  return out;
}

std::vector<GapPass> gapFillPasses(const TriangleMesh& region, const std::vector<double>& distance,
                                   const std::vector<std::vector<Eigen::Vector3d>>& passes,
                                   double width) {
  std::vector<GapPass> out;
  const size_t nv = region.vertices.size();
  if (region.triangles.empty() || distance.size() != nv)
    return out;
  // The nearest boundary vertex of every vertex, along the edges (multi-source Dijkstra): where
  // neighbours take theirs from far apart on the boundary, the medial axis passes between them.
  std::unordered_map<uint64_t, int32_t> faces;
  std::vector<std::vector<int32_t>> neighbours(nv);
  for (const auto& t : region.triangles)
    for (int e = 0; e < 3; ++e) {
      const int32_t u = t[e], v = t[(e + 1) % 3];
      if (faces[edgeKey(u, v)]++ == 0) {
        neighbours[size_t(u)].push_back(v);
        neighbours[size_t(v)].push_back(u);
      }
    }
  std::vector<double> reach(nv, std::numeric_limits<double>::infinity());
  std::vector<int32_t> source(nv, -1);
  using Item = std::pair<double, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (const auto& t : region.triangles)
    for (int e = 0; e < 3; ++e) {
      const int32_t u = t[e], v = t[(e + 1) % 3];
      if (faces[edgeKey(u, v)] != 1)
        continue;
      for (int32_t b : {u, v})
        if (source[size_t(b)] < 0) {
          source[size_t(b)] = b;
          reach[size_t(b)] = 0.0;
          queue.emplace(0.0, b);
        }
    }
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > reach[size_t(u)])
      continue;
    for (int32_t v : neighbours[size_t(u)]) {
      const double dv = d + (region.vertices[size_t(u)] - region.vertices[size_t(v)]).norm();
      if (dv < reach[size_t(v)] ||
          (dv == reach[size_t(v)] && source[size_t(u)] < source[size_t(v)])) {
        reach[size_t(v)] = dv;
        source[size_t(v)] = source[size_t(u)];
        queue.emplace(dv, v);
      }
    }
  }
  auto depth = [&](int32_t v) {
    const double d = distance[size_t(v)];
    return std::isfinite(d) ? d : reach[size_t(v)];
  };
  // An edge crosses the medial axis where its ends' boundary points are farther apart than the
  // edge's length twice over and than the depth (a corner of 110 degrees or sharper, a ridge).
  auto crossesAxis = [&](int32_t u, int32_t v) {
    if (source[size_t(u)] < 0 || source[size_t(v)] < 0 || source[size_t(u)] == source[size_t(v)])
      return false;
    if (reach[size_t(u)] == 0.0 && reach[size_t(v)] == 0.0)
      return faces[edgeKey(u, v)] == 2; // across a ribbon one triangle wide, boundary to boundary
    const double apart =
        (region.vertices[size_t(source[size_t(u)])] - region.vertices[size_t(source[size_t(v)])])
            .norm();
    const double length = (region.vertices[size_t(u)] - region.vertices[size_t(v)]).norm();
    return apart > std::max(2.0 * length, 1.2 * std::max(depth(u), depth(v)));
  };

  // The axis as a graph: a node where it crosses an edge (where the two fronts meet), joined
  // across each triangle; a triangle crossed on all three edges gets a node at its centre.
  std::vector<Eigen::Vector3d> node;
  std::vector<double> nodeDepth;
  std::vector<std::vector<int32_t>> links;
  std::unordered_map<uint64_t, int32_t> nodeOfEdge;
  std::map<int32_t, std::vector<int32_t>> atCorner; // vertex -> lone triangles' centres there
  auto addNode = [&](const Eigen::Vector3d& p, double d) {
    node.push_back(p);
    nodeDepth.push_back(d);
    links.emplace_back();
    return int32_t(node.size() - 1);
  };
  auto link = [&](int32_t a, int32_t b) {
    links[size_t(a)].push_back(b);
    links[size_t(b)].push_back(a);
  };
  for (const auto& t : region.triangles) {
    int32_t crossing[3];
    int count = 0;
    for (int e = 0; e < 3; ++e) {
      const int32_t u = t[e], v = t[(e + 1) % 3];
      if (!crossesAxis(u, v))
        continue;
      const auto [it, added] = nodeOfEdge.try_emplace(edgeKey(u, v), int32_t(node.size()));
      if (added) {
        const Eigen::Vector3d& a = region.vertices[size_t(u)];
        const Eigen::Vector3d& b = region.vertices[size_t(v)];
        const double length = (b - a).norm();
        const double s = length > 0.0
                             ? std::clamp((depth(v) - depth(u) + length) / (2.0 * length), 0.0, 1.0)
                             : 0.5;
        addNode(a + s * (b - a), depth(u) + s * length);
      }
      crossing[count++] = it->second;
    }
    const Eigen::Vector3d& a = region.vertices[size_t(t[0])];
    const Eigen::Vector3d& b = region.vertices[size_t(t[1])];
    const Eigen::Vector3d& c = region.vertices[size_t(t[2])];
    // Where an ear or a lone triangle ends the axis, its centre (at its inradius) ends it.
    auto centre = [&] {
      const double perimeter = (b - a).norm() + (c - b).norm() + (a - c).norm();
      const double inradius = perimeter > 0.0 ? (b - a).cross(c - a).norm() / perimeter : 0.0;
      return addNode((a + b + c) / 3.0, inradius);
    };
    if (count == 0) {
      bool lone = true;
      for (int e = 0; e < 3; ++e)
        lone &= faces[edgeKey(t[e], t[(e + 1) % 3])] == 1;
      if (!lone)
        continue;
      const int32_t middle = centre(); // joined to what shares its corners, below
      for (int k = 0; k < 3; ++k)
        atCorner[t[k]].push_back(middle);
    } else if (count == 1) {
      link(crossing[0], centre());
    } else if (count == 2) {
      link(crossing[0], crossing[1]);
    } else if (count == 3) {
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      double d = 0.0;
      for (int32_t c : crossing) {
        centre += node[size_t(c)] / 3.0;
        d = std::max(d, nodeDepth[size_t(c)]);
      }
      const int32_t middle = addNode(centre, d);
      for (int32_t c : crossing)
        link(middle, c);
    }
  }
  // Lone triangles touch the rest at corners only (the dual contouring's lace where G is
  // rough): their centres join the nodes at those corners into chains.
  for (const auto& [corner, lone] : atCorner) {
    std::vector<int32_t> near = lone;
    for (int32_t v : neighbours[size_t(corner)]) {
      const auto it = nodeOfEdge.find(edgeKey(corner, v));
      if (it != nodeOfEdge.end())
        near.push_back(it->second);
    }
    for (size_t i = 0; i + 1 < near.size(); ++i)
      if (i < lone.size())
        link(near[i], near[i + 1]);
  }
  if (node.empty())
    return out;

  // The bare stretches of the axis: farther than a bead's half width from the passes, and not
  // so near the boundary that the bead would be a thread; one node on either side joins them
  // to what is covered.
  SegmentBins printed(width);
  for (const auto& p : passes)
    printed.insertPolyline(p, 0.5 * width);
  std::vector<double> bare(node.size());
  std::vector<uint8_t> keep(node.size(), 0);
  for (size_t i = 0; i < node.size(); ++i) {
    bare[i] = std::min(width, printed.distance(node[i]));
    keep[i] = bare[i] > kCoverageRadius * width && nodeDepth[i] >= 0.1 * width;
  }
  std::vector<uint8_t> grown = keep;
  for (size_t i = 0; i < node.size(); ++i)
    if (keep[i])
      for (int32_t j : links[i])
        grown[size_t(j)] = 1;
  keep = std::move(grown);

  // Chains through the kept nodes, each walked until it meets a taken edge, from the ends first.
  std::set<std::pair<int32_t, int32_t>> walked;
  auto free = [&](int32_t a, int32_t b) {
    return keep[size_t(b)] && !walked.count({std::min(a, b), std::max(a, b)});
  };
  auto nextFree = [&](int32_t a) { // the lowest-numbered kept neighbour by an unwalked edge
    int32_t next = -1;
    for (int32_t b : links[size_t(a)])
      if (free(a, b) && (next < 0 || b < next))
        next = b;
    return next;
  };
  auto degree = [&](int32_t a) {
    int n = 0;
    for (int32_t b : links[size_t(a)])
      n += keep[size_t(b)] ? 1 : 0;
    return n;
  };
  std::vector<std::vector<int32_t>> chains;
  for (int round = 0; round < 2; ++round)
    for (int32_t start = 0; start < int32_t(node.size()); ++start) {
      if (!keep[size_t(start)] || (round == 0 && degree(start) % 2 == 0))
        continue;
      while (true) {
        int32_t at = start, next = nextFree(at);
        if (next < 0)
          break;
        std::vector<int32_t> chain{at};
        for (; next >= 0; next = nextFree(at)) {
          walked.insert({std::min(at, next), std::max(at, next)});
          chain.push_back(next);
          at = next;
        }
        chains.push_back(std::move(chain));
      }
    }

  for (const std::vector<int32_t>& chain : chains) {
    // Worth a pass where half a width or more of the axis is bare (a right angle's corner
    // leaves 0.41 w between its contours' corners, a ridge or a sharp corner more).
    double bareLength = 0.0;
    for (size_t k = 1; k < chain.size(); ++k)
      if (bare[size_t(chain[k - 1])] > kCoverageRadius * width &&
          bare[size_t(chain[k])] > kCoverageRadius * width)
        bareLength += (node[size_t(chain[k])] - node[size_t(chain[k - 1])]).norm();
    if (bareLength < 0.5 * width)
      continue;
    GapPass pass;
    for (int32_t i : chain) {
      pass.points.push_back(node[size_t(i)]);
      // The bead fills what the passes leave (2 * bare - width across) and stays inside.
      const double gap = std::min(2.0 * nodeDepth[size_t(i)], 2.0 * bare[size_t(i)] - width);
      pass.flow.push_back(std::clamp(gap / width, 0.25, 1.0));
    }
    smoothInterior(pass.points); // the crossings zigzag about the axis
    out.push_back(std::move(pass));
  }
  return out;
}

double coverage(const TriangleMesh& surface,
                const std::vector<std::vector<Eigen::Vector3d>>& polylines, double radius,
                int64_t maxSamples, int64_t* samples,
                const std::vector<std::vector<double>>* flows) {
  SegmentBins bins(2.0 * radius);
  for (size_t l = 0; l < polylines.size(); ++l) {
    const std::vector<Eigen::Vector3d>& line = polylines[l];
    const std::vector<double>* flow =
        flows && l < flows->size() && (*flows)[l].size() == line.size() ? &(*flows)[l] : nullptr;
    for (size_t i = 0; i + 1 < line.size(); ++i)
      bins.insert(line[i], line[i + 1],
                  flow ? radius * std::min(1.0, std::max((*flow)[i], (*flow)[i + 1])) : radius);
  }
  const double area = surface.area();
  const double sampleArea =
      std::max(0.25 * radius * radius, area / double(std::max<int64_t>(1, maxSamples)));
  // Barycentric points spread over a triangle, taken in turn as its area earns samples.
  static const double kSpread[8][2] = {{1 / 3.0, 1 / 3.0}, {0.6, 0.2},  {0.2, 0.6},  {0.2, 0.2},
                                       {0.45, 0.45},       {0.1, 0.45}, {0.45, 0.1}, {0.7, 0.1}};
  int64_t taken = 0, covered = 0;
  double earned = 0.0;
  int turn = 0;
  for (const auto& t : surface.triangles) {
    const Eigen::Vector3d& a = surface.vertices[size_t(t[0])];
    const Eigen::Vector3d& b = surface.vertices[size_t(t[1])];
    const Eigen::Vector3d& c = surface.vertices[size_t(t[2])];
    earned += 0.5 * (b - a).cross(c - a).norm() / sampleArea;
    while (earned >= 1.0) {
      earned -= 1.0;
      const double* w = kSpread[turn++ % 8];
      ++taken;
      covered += bins.covers(a + w[0] * (b - a) + w[1] * (c - a));
    }
  }
  if (samples)
    *samples = taken;
  return taken > 0 ? double(covered) / double(taken) : 1.0;
}

Toolpaths computeToolpaths(const WorkingSurfaces& surfaces, const VoxelGrid& grid,
                           const GrowingField& growing, const CellModel& cell,
                           const ToolpathOptions& options, Progress* progress) {
  Stopwatch total;
  Toolpaths out;
  const double width = options.pathWidth > 0.0 ? options.pathWidth : 1.25 * grid.width;
  if (!std::isfinite(width))
    throw Error("--path-width must be a positive number of millimetres");
  out.pathWidth = width;
  const double bridgeBelow =
      options.bridgeHolesBelow >= 0.0 ? options.bridgeHolesBelow : 2.0 * kPi * width;
  const double cornerTolerance =
      options.cornerTolerance >= 0.0 ? options.cornerTolerance : 0.1 * width;

  // The regions of every layer, each contoured on its own.
  struct Job {
    int32_t layer; // in surfaces.layers
    int32_t region;
    TriangleMesh mesh;
    std::vector<double> distance;
    SpiralTree tree;
    bool fellBack = false;
    bool support = false; // over support voxels: every pass of it is support
  };
  std::vector<Job> jobs;
  for (size_t l = 0; l < surfaces.layers.size(); ++l)
    for (int32_t r = 0; r < surfaces.layers[l].regions; ++r) {
      TriangleMesh mesh = regionMesh(surfaces.layers[l], r);
      out.holesBridged += bridgeSmallHoles(mesh, bridgeBelow);
      const WorkingSurface& layer = surfaces.layers[l];
      bool support = false; // a region is all support or none: its first triangle says which
      if (!layer.support.empty()) {
        const auto first = std::find(layer.region.begin(), layer.region.end(), r);
        support =
            first != layer.region.end() && layer.isSupport(int32_t(first - layer.region.begin()));
      }
      jobs.push_back({int32_t(l), r, std::move(mesh), {}, {}, false, support});
    }
  // Larger regions first, so that the threads finish together.
  std::vector<size_t> bySize(jobs.size());
  std::iota(bySize.begin(), bySize.end(), 0);
  std::stable_sort(bySize.begin(), bySize.end(), [&](size_t a, size_t b) {
    return jobs[a].mesh.triangles.size() > jobs[b].mesh.triangles.size();
  });

  Stopwatch clock;
  std::atomic<int64_t> done{0};
  // One job at a time per thread (simple_partitioner): the default partitioner hands each
  // thread a run of consecutive jobs, and the first run, of the largest regions, kept the
  // other thread idle for most of the stage.
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, jobs.size(), 1),
      [&](const tbb::blocked_range<size_t>& r) {
        for (size_t n = r.begin(); n != r.end(); ++n) {
          Job& job = jobs[bySize[n]];
          job.distance = distancesFromBoundary(job.mesh, width, options.geodesic, &job.fellBack);
          reportProgress(progress, 0.6 * double(++done) / double(jobs.size()));
        }
      },
      tbb::simple_partitioner());
  // The heat method's error, measured against the exact distances on a few of the regions
  // (the largest, and every 50th): reported, never assumed.
  if (options.geodesic == GeodesicMethod::Heat) {
    std::vector<size_t> sample;
    for (size_t n = 0; n < bySize.size(); ++n)
      if (n < 3 || n % 50 == 0)
        sample.push_back(bySize[n]);
    std::vector<double> largest(sample.size(), 0.0), sum(sample.size(), 0.0);
    std::vector<int64_t> count(sample.size(), 0);
    tbb::parallel_for(size_t(0), sample.size(), [&](size_t s) {
      const Job& job = jobs[sample[s]];
      if (job.fellBack)
        return; // its distances are the exact ones already
      const std::vector<double> exact =
          distancesFromBoundary(job.mesh, width, GeodesicMethod::Exact);
      for (size_t v = 0; v < exact.size(); ++v)
        if (std::isfinite(exact[v]) && std::isfinite(job.distance[v])) {
          const double e = std::abs(exact[v] - job.distance[v]);
          largest[s] = std::max(largest[s], e);
          sum[s] += e;
          ++count[s];
        }
    });
    const int64_t vertices = std::accumulate(count.begin(), count.end(), int64_t(0));
    for (const Job& job : jobs)
      out.heatError.fallbacks += job.fellBack;
    out.heatError.regions = int64_t(
        std::count_if(sample.begin(), sample.end(), [&](size_t j) { return !jobs[j].fellBack; }));
    out.heatError.vertices = vertices;
    out.heatError.max = largest.empty() ? 0.0 : *std::max_element(largest.begin(), largest.end());
    out.heatError.mean =
        vertices > 0 ? std::accumulate(sum.begin(), sum.end(), 0.0) / double(vertices) : 0.0;
  }
  out.secondsGeodesic = clock.seconds();

  clock = Stopwatch();
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, jobs.size(), 1),
      [&](const tbb::blocked_range<size_t>& r) {
        for (size_t n = r.begin(); n != r.end(); ++n) {
          Job& job = jobs[bySize[n]];
          job.tree = buildSpiralTree(job.mesh, job.distance, width, options.fillBareSpots);
        }
      },
      tbb::simple_partitioner());
  checkCancel(progress);
  // A dot is worth its travel only where no other pass of its layer lies within a width of it:
  // what is printed over it rests on that pass instead.
  std::vector<size_t> layerStart{0};
  for (size_t n = 1; n <= jobs.size(); ++n)
    if (n == jobs.size() || jobs[n].layer != jobs[n - 1].layer)
      layerStart.push_back(n);
  std::vector<uint8_t> neighboured(jobs.size(), 0);
  tbb::parallel_for(size_t(0), layerStart.size() - 1, [&](size_t g) {
    for (size_t j = layerStart[g]; j < layerStart[g + 1]; ++j) {
      if (!jobs[j].tree.dot)
        continue;
      const Eigen::Vector3d middle =
          0.5 * (jobs[j].tree.spines.front().front() + jobs[j].tree.spines.front().back());
      auto near = [&](const std::vector<Eigen::Vector3d>& points) {
        return std::any_of(points.begin(), points.end(), [&](const Eigen::Vector3d& p) {
          return (p - middle).squaredNorm() < width * width;
        });
      };
      for (size_t k = layerStart[g]; k < layerStart[g + 1] && !neighboured[j]; ++k) {
        const SpiralTree& other = jobs[k].tree;
        if (other.dot)
          continue;
        bool found = false;
        for (const SpiralTree::Loop& loop : other.loops)
          found = found || near(loop.points);
        for (const std::vector<Eigen::Vector3d>& spine : other.spines)
          found = found || near(spine);
        for (const GapPass& gap : other.gaps)
          found = found || near(gap.points);
        neighboured[j] = found;
      }
    }
  });
  for (size_t j = 0; j < jobs.size(); ++j)
    if (neighboured[j]) {
      jobs[j].tree.spines.clear();
      jobs[j].tree.dot = false;
    }
  // In printing order: layer by layer, each region's spirals from the end of the path before.
  Eigen::Vector3d at = grid.origin;
  size_t first = 0;
  for (size_t l = 0; l < surfaces.layers.size(); ++l) {
    size_t last = first;
    while (last < jobs.size() && jobs[last].layer == int32_t(l))
      ++last;
    std::vector<uint8_t> taken(last - first, 0);
    int32_t order = 0;
    for (size_t count = first; count < last; ++count) {
      // The nearest region not yet printed (by its outermost contours); empty ones last.
      size_t pick = last;
      double best = std::numeric_limits<double>::infinity();
      for (size_t j = first; j < last; ++j) {
        if (taken[j - first])
          continue;
        double d = std::numeric_limits<double>::infinity();
        for (const auto& loop : jobs[j].tree.loops)
          if (loop.level == 0)
            for (const Eigen::Vector3d& p : loop.points)
              d = std::min(d, (p - at).squaredNorm());
        for (const auto& spine : jobs[j].tree.spines)
          d = std::min({d, (spine.front() - at).squaredNorm(), (spine.back() - at).squaredNorm()});
        if (pick == last || d < best) {
          best = d;
          pick = j;
        }
      }
      taken[pick - first] = 1;
      const Job& job = jobs[pick];
      std::vector<Emitted> spirals = emitSpirals(job.tree, at);
      appendGapFills(job.tree.gaps, at, spirals);
      out.bareSpotPaths += job.tree.spots;
      if (spirals.empty()) {
        ++out.regionsWithoutPath;
        out.areaWithoutPath += job.mesh.area();
      }
      for (Emitted& s : spirals) {
        Toolpath path;
        path.layer = surfaces.layers[l].index;
        path.region = job.region;
        path.path = order++;
        path.kind = job.support ? PassKind::Support : s.kind;
        path.flow = s.flow.empty() ? std::vector<double>(s.points.size(), 1.0) : std::move(s.flow);
        path.points = resample(s.points, options.sampleSpacing, &path.flow, cornerTolerance);
        out.paths.push_back(std::move(path));
      }
    }
    first = last;
  }
  out.secondsSpiral = clock.seconds();
  reportProgress(progress, 0.7);

  // Orientations (§5.2): away from the nearest point of the earlier layers (the platform's
  // normal on the first), tilted off the printed material where the head would meet it,
  // low-pass filtered, and subdivided at crests.
  clock = Stopwatch();
  TriangleBins earlier(2.0 * grid.width);
  {
    TriangleMesh plate;
    for (const Eigen::Vector2d& p : cell.platform.outline)
      plate.vertices.emplace_back(p.x(), p.y(), grid.origin.z());
    for (int32_t i = 1; i + 1 < int32_t(plate.vertices.size()); ++i)
      plate.triangles.push_back({0, i, i + 1});
    earlier.insert(plate, -1);
  }
  std::vector<int32_t> listIndex; // WorkingSurface::index -> position in surfaces.layers
  for (size_t l = 0; l < surfaces.layers.size(); ++l) {
    earlier.insert(surfaces.layers[l].mesh, int32_t(l));
    listIndex.resize(size_t(surfaces.layers[l].index) + 1, -1);
    listIndex[size_t(surfaces.layers[l].index)] = int32_t(l);
  }
  const double clearance = options.nozzle.clearance >= 0.0 ? options.nozzle.clearance : width;
  const HeadCheck head(grid, growing, options.nozzle, clearance);
  const PrintHead printHead = PrintHead::of(options.nozzle, width);
  auto intoCell = [&](const Eigen::Vector3d& q, const Eigen::Vector3d& t) {
    return cell.headInto(printHead, q, t) != nullptr;
  };
  // What the machine allows: the head off the cell and clear of what carries the plate, the
  // direction within the table's tilt.
  const double lowestZ = std::cos(options.maxTiltDeg * kPi / 180.0) - 1e-9;
  auto allowed = [&](const Eigen::Vector3d& q, const Eigen::Vector3d& t) {
    return t.z() >= lowestZ && !intoCell(q, t) && !cell.headNearCarrier(printHead, q, t);
  };
  // HeadCheck's limit for a path: the voxels printed before its layer are those grown below the
  // middle of its isovalues.
  auto voxelLimit = [&](const Toolpath& path) {
    const WorkingSurface& surface = surfaces.layers[size_t(listIndex[size_t(path.layer)])];
    return 0.5 * (surface.isovalue + surface.previousIsovalue);
  };
  const double maxStep = options.maxOrientationStepDeg * kPi / 180.0;
  std::vector<int64_t> corrected(out.paths.size(), 0), filtered(out.paths.size(), 0),
      added(out.paths.size(), 0), violations(out.paths.size(), 0),
      cellCorrected(out.paths.size(), 0);
  std::vector<std::vector<Eigen::Vector3d>> gougeAt(out.paths.size());
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, out.paths.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t n = r.begin(); n != r.end(); ++n) {
          Toolpath& path = out.paths[n];
          const int32_t l = listIndex[size_t(path.layer)];
          const double limit = voxelLimit(path);
          path.directions.resize(path.points.size());
          for (size_t i = 0; i < path.points.size(); ++i) {
            const Eigen::Vector3d& q = path.points[i];
            Eigen::Vector3d t(0, 0, 1);
            if (l > 0) {
              const TriangleBins::Nearest c = earlier.nearest(q, l);
              if (std::isfinite(c.distance) && c.distance > 1e-9) {
                t = (q - c.point) / c.distance;
              } else {
                // Nothing printed near: the layer's own normal (it faces the growth of G).
                const TriangleBins::Nearest own = earlier.nearest(q, l + 1);
                if (own.triangle >= 0) {
                  const auto& k = earlier.corners(own.triangle);
                  const Eigen::Vector3d normal = (k[1] - k[0]).cross(k[2] - k[0]);
                  if (normal.norm() > 0.0)
                    t = normal.normalized();
                }
              }
            }
            const bool gouges = head.collides(q, t, limit), meetsCell = !allowed(q, t);
            if (gouges || meetsCell) {
              // The least tilt that frees the head of the printed material and the cell, still
              // pointing away from the earlier layers; the cell may ask for more tilt than the
              // material (a direction under the plate's rim).
              const std::optional<Eigen::Vector3d> freed =
                  leastTilt(t, meetsCell ? 120 : 45, [&](const Eigen::Vector3d& c) {
                    return !head.collides(q, c, limit) && allowed(q, c);
                  });
              if (freed)
                t = *freed;
              (meetsCell ? cellCorrected : corrected)[n] += freed.has_value();
            }
            path.directions[i] = t;
          }
          // A pass a fraction of a width long (a dot, dotSpine) is laid with the head held
          // still: turned between its ends, the head would sweep about for no bead.
          if (path.points.size() == 2 && (path.points[1] - path.points[0]).norm() < 0.25 * width &&
              !head.collides(path.points[1], path.directions[0], limit) &&
              allowed(path.points[1], path.directions[0]))
            path.directions[1] = path.directions[0];
          // Low-pass filter where neighbouring orientations differ by more than the limit.
          const size_t count = path.directions.size();
          std::vector<uint8_t> moved(count, 0);
          for (int iteration = 0; iteration < 50; ++iteration) {
            std::vector<size_t> rough;
            for (size_t i = 0; i + 1 < count; ++i)
              if (angleBetween(path.directions[i], path.directions[i + 1]) > maxStep)
                rough.push_back(i);
            if (rough.empty())
              break;
            std::vector<Eigen::Vector3d> smooth = path.directions;
            for (size_t i : rough)
              for (size_t j = i > 0 ? i - 1 : 0; j <= std::min(count - 1, i + 2); ++j) {
                const Eigen::Vector3d& prev = path.directions[j > 0 ? j - 1 : j];
                const Eigen::Vector3d& next = path.directions[std::min(count - 1, j + 1)];
                // Neighbours turned against it can cancel it out: then it stays as it is.
                // Nor does the filter turn the head into the cell.
                const Eigen::Vector3d sum = prev + 2.0 * path.directions[j] + next;
                if (sum.norm() > 1e-6 && allowed(path.points[j], sum.normalized())) {
                  smooth[j] = sum.normalized();
                  moved[j] = 1;
                }
              }
            path.directions = std::move(smooth);
          }
          filtered[n] = std::count(moved.begin(), moved.end(), uint8_t(1));
          // Crests: subdivide what is still too steep, the head turning through directions
          // clear of the material and the cell (turnBetween).
          std::vector<Eigen::Vector3d> points{path.points.front()},
              directions{path.directions.front()};
          std::vector<double> flow{path.flow.front()};
          auto clear = [&](const Eigen::Vector3d& q, const Eigen::Vector3d& c) {
            return !head.collides(q, c, limit) && allowed(q, c);
          };
          std::vector<TurnStep> turn;
          for (size_t i = 0; i + 1 < count; ++i) {
            turn.clear();
            turnBetween(path.directions[i], path.directions[i + 1], path.points[i],
                        path.points[i + 1], maxStep, clear, turn);
            for (const TurnStep& step : turn) {
              const double s = step.at;
              points.push_back(path.points[i] + s * (path.points[i + 1] - path.points[i]));
              directions.push_back(step.direction);
              flow.push_back(path.flow[i] + s * (path.flow[i + 1] - path.flow[i]));
            }
            points.back() = path.points[i + 1];
            directions.back() = path.directions[i + 1];
            flow.back() = path.flow[i + 1];
            added[n] += int64_t(turn.size()) - 1;
          }
          path.points = std::move(points);
          path.directions = std::move(directions);
          path.flow = std::move(flow);
          for (size_t i = 0; i < path.points.size(); ++i) {
            if (head.collides(path.points[i], path.directions[i], limit)) {
              ++violations[n];
              if (gougeAt[n].size() < 100)
                gougeAt[n].push_back(path.points[i]);
            }
          }
        }
      });
  // A pass along a sliver or a gap is worth printing only where the head fits: slivers lie where
  // layers end in tight places, and one that still gouges is left out (and counted).
  {
    size_t kept = 0;
    std::map<int32_t, int32_t> order; // per layer, the paths kept so far
    for (size_t n = 0; n < out.paths.size(); ++n) {
      // Support holds up what comes after it: kept like a spiral, its violations counted.
      const PassKind kind = out.paths[n].kind;
      if (kind != PassKind::Spiral && kind != PassKind::Support && violations[n] > 0) {
        ++(out.paths[n].kind == PassKind::Sliver ? out.sliversLeftOut : out.gapFillLeftOut);
        continue;
      }
      out.paths[n].path = order[out.paths[n].layer]++;
      if (kept != n) {
        out.paths[kept] = std::move(out.paths[n]);
        corrected[kept] = corrected[n];
        filtered[kept] = filtered[n];
        added[kept] = added[n];
        violations[kept] = violations[n];
        gougeAt[kept] = std::move(gougeAt[n]);
        cellCorrected[kept] = cellCorrected[n];
      }
      ++kept;
    }
    out.paths.resize(kept);
  }
  out.secondsOrient = clock.seconds();
  reportProgress(progress, 0.9);

  const double h = surfaces.layerHeight > 0.0 ? surfaces.layerHeight : width;
  out.layerHeight = h;
  clock = Stopwatch();
  layBeads(out, boundaryEdges(surfaces.layers), grid.origin.z());
  out.secondsThickness = clock.seconds();

  // The head against the beads as they are laid (the verification's model of them): where it
  // meets one laid before its sample, the least tilt that frees it of them, of the cell and of
  // the printed voxels. The voxels are coarser than the beads, and the beads are where they
  // settle only now.
  clock = Stopwatch();
  // The paths' samples as they lie, in printing order, as the beads are built from them; each
  // path's first row in firstRow, and the rows' count last.
  auto rowsOfPaths = [&](std::vector<size_t>& firstRow) {
    firstRow.assign(out.paths.size() + 1, 0);
    for (size_t n = 0; n < out.paths.size(); ++n)
      firstRow[n + 1] = firstRow[n] + out.paths[n].points.size();
    return materialRows(out); // out.layerHeight is h
  };
  constexpr double kMargin = 0.02; // mm inside the verification's tolerance
  {
    std::vector<size_t> firstRow;
    const std::vector<MaterialRow> rows = rowsOfPaths(firstRow);
    std::vector<std::pair<uint32_t, uint32_t>> of; // (path, sample) of each row
    of.reserve(rows.size());
    for (size_t n = 0; n < out.paths.size(); ++n)
      for (size_t i = 0; i < out.paths[n].points.size(); ++i)
        of.emplace_back(uint32_t(n), uint32_t(i));
    const Material material = buildMaterial(rows, width, h);
    auto intoBeads = [&](size_t r, const Eigen::Vector3d& q, const Eigen::Vector3d& t) {
      return headIntoBeads(material, printHead, q, t, int32_t(r), kMargin, true).has_value();
    };
    std::vector<uint8_t> freed(rows.size(), 0);
    tbb::parallel_for(size_t(0), rows.size(), [&](size_t r) {
      const Eigen::Vector3d q = rows[r].point, t = rows[r].direction;
      if (!intoBeads(r, q, t))
        return;
      const double limit = voxelLimit(out.paths[of[r].first]);
      const std::optional<Eigen::Vector3d> c = leastTilt(t, 120, [&](const Eigen::Vector3d& c) {
        return !intoBeads(r, q, c) && allowed(q, c) && !head.collides(q, c, limit);
      });
      if (c) {
        out.paths[of[r].first].directions[of[r].second] = *c;
        freed[r] = 1;
        return;
      }
    });
    out.beadsCorrected = std::count(freed.begin(), freed.end(), uint8_t(1));
    // Between two samples whose heads are clear the machines turn the head on the way (the
    // direction slerped, as near as the arm's and the table's interpolation make it), and it
    // can sweep into a bead laid before or the cell. Each move is checked at poses at most
    // kSweepMm of the tip and kSweepRad of the direction apart (as verify steps them); where
    // the head meets something it gets a sample there, with the least tilt that frees the head,
    // and the two moves it splits into are checked again, kSweepDepth deep at most.
    constexpr double kSweepMm = 0.5;
    constexpr double kSweepRad = 2.0 * kPi / 180.0;
    constexpr int kSweepDepth = 4;
    struct Inserted {
      double at; // along the segment, 0 to 1
      Eigen::Vector3d direction;
    };
    std::vector<std::vector<Inserted>> inserted(rows.size());
    tbb::parallel_for(size_t(1), rows.size(), [&](size_t r) {
      if (rows[r].pathStart)
        return;
      const Toolpath& path = out.paths[of[r].first];
      const size_t i = of[r].second;
      const Eigen::Vector3d a = path.points[i - 1], ab = path.points[i] - a;
      const double length = ab.norm();
      const double limit = voxelLimit(path);
      struct Span {
        double s0, s1;
        Eigen::Vector3d t0, t1;
        int depth;
      };
      std::vector<Span> spans{{0.0, 1.0, path.directions[i - 1], path.directions[i], 0}};
      std::vector<Inserted>& list = inserted[r];
      while (!spans.empty()) {
        const Span span = spans.back();
        spans.pop_back();
        const int m = std::max({2, int(std::ceil((span.s1 - span.s0) * length / kSweepMm)),
                                int(std::ceil(angleBetween(span.t0, span.t1) / kSweepRad))});
        for (int j = 1; j < m; ++j) {
          const double f = double(j) / m, at = span.s0 + f * (span.s1 - span.s0);
          const Eigen::Vector3d q = a + at * ab, t = slerp(span.t0, span.t1, f);
          if (!intoBeads(r, q, t) && !intoCell(q, t))
            continue;
          // With none that frees it, the move stays as it was (verify shows it).
          const std::optional<Eigen::Vector3d> c = leastTilt(t, 45, [&](const Eigen::Vector3d& c) {
            return !intoBeads(r, q, c) && allowed(q, c) && !head.collides(q, c, limit);
          });
          if (c) {
            list.push_back({at, *c});
            if (span.depth + 1 < kSweepDepth) {
              spans.push_back({span.s0, at, span.t0, *c, span.depth + 1});
              spans.push_back({at, span.s1, *c, span.t1, span.depth + 1});
            }
          }
          break;
        }
      }
      std::sort(list.begin(), list.end(),
                [](const Inserted& x, const Inserted& y) { return x.at < y.at; });
    });
    // A tilted sample may turn more than the step allowed from its neighbours: subdivided there
    // as at crests, what the samples carry interpolated.
    std::vector<uint8_t> touched(out.paths.size(), 0);
    for (size_t r = 0; r < rows.size(); ++r) {
      touched[of[r].first] |= freed[r] || !inserted[r].empty();
      out.middlesAdded += int64_t(inserted[r].size());
    }
    for (size_t n = 0; n < out.paths.size(); ++n) {
      if (!touched[n])
        continue;
      Toolpath& p = out.paths[n];
      Toolpath s = p;
      s.points = {p.points.front()};
      s.directions = {p.directions.front()};
      s.flow = {p.flow.front()};
      s.thickness = {p.thickness.front()};
      struct Sample {
        Eigen::Vector3d point, direction;
        double flow, thickness;
      };
      // From s's last sample to b, in steps of at most maxStep.
      auto append = [&](const Sample& b) {
        const Sample a{s.points.back(), s.directions.back(), s.flow.back(), s.thickness.back()};
        const double angle = angleBetween(a.direction, b.direction);
        const int pieces = angle > maxStep ? int(std::ceil(angle / maxStep)) : 1;
        for (int k = 1; k <= pieces; ++k) {
          const double f = double(k) / pieces;
          s.points.push_back(a.point + f * (b.point - a.point));
          s.directions.push_back(k == pieces ? b.direction : slerp(a.direction, b.direction, f));
          s.flow.push_back(a.flow + f * (b.flow - a.flow));
          s.thickness.push_back(a.thickness + f * (b.thickness - a.thickness));
        }
        return pieces - 1;
      };
      for (size_t i = 0; i + 1 < p.points.size(); ++i) {
        const Sample b{p.points[i + 1], p.directions[i + 1], p.flow[i + 1], p.thickness[i + 1]};
        for (const Inserted& m : inserted[firstRow[n] + i + 1])
          out.subdivided += append({p.points[i] + m.at * (b.point - p.points[i]), m.direction,
                                    p.flow[i] + m.at * (b.flow - p.flow[i]),
                                    p.thickness[i] + m.at * (b.thickness - p.thickness[i])});
        out.subdivided += append(b);
      }
      p = std::move(s);
    }
  }

  for (size_t n = 0; n < out.paths.size(); ++n) {
    out.gougingCorrected += corrected[n];
    out.filtered += filtered[n];
    out.subdivided += added[n];
    out.gougingViolations += violations[n];
    for (const Eigen::Vector3d& g : gougeAt[n])
      if (out.gougingAt.size() < 100)
        out.gougingAt.push_back(g);
    out.cellCorrected += cellCorrected[n];
  }
  // A sample whose head still meets the plate or the adapter, or a bead laid before it, as the
  // samples finally lie (the beads centred in their room, the turns subdivided), with every
  // direction tried, is left out of its path: the path ends before it and a new one starts after
  // it, so that no output puts the head into the cell or the part (the machines turn the head
  // over the travel between, clear of both), and a piece of one sample (no bead) goes with it.
  // Counted and located, as the robot counts the samples it has no pose for.
  {
    enum Into : uint8_t { kNothing, kCell, kBead };
    std::vector<size_t> firstRow;
    const std::vector<MaterialRow> rows = rowsOfPaths(firstRow);
    const Material material = buildMaterial(rows, width, h);
    std::vector<uint8_t> intoRow(rows.size(), kNothing);
    tbb::parallel_for(size_t(0), rows.size(), [&](size_t r) {
      const MaterialRow& row = rows[r];
      if (intoCell(row.point, row.direction))
        intoRow[r] = kCell;
      else if (headIntoBeads(material, printHead, row.point, row.direction, int32_t(r), kMargin,
                             true))
        intoRow[r] = kBead;
    });
    auto leaveOut = [&](const Eigen::Vector3d& at, uint8_t into) {
      int64_t& count = into == kBead ? out.beadContacts : out.cellContacts;
      std::vector<Eigen::Vector3d>& where = into == kBead ? out.beadContactsAt : out.cellContactsAt;
      if (count++ < 100)
        where.push_back(at);
    };
    std::vector<Toolpath> split;
    split.reserve(out.paths.size());
    std::map<int32_t, int32_t> order; // per layer, the paths so far
    for (size_t n = 0; n < out.paths.size(); ++n) {
      Toolpath& p = out.paths[n];
      const size_t m = p.points.size();
      const std::vector<uint8_t> into(intoRow.begin() + std::ptrdiff_t(firstRow[n]),
                                      intoRow.begin() + std::ptrdiff_t(firstRow[n + 1]));
      const bool any = std::any_of(into.begin(), into.end(), [](uint8_t x) { return x != 0; });
      if (!any) {
        p.path = order[p.layer]++;
        split.push_back(std::move(p));
        continue;
      }
      for (size_t i = 0; i < m;) {
        size_t j = i;
        while (j < m && !into[j])
          ++j;
        if (j - i >= 2) {
          Toolpath& piece = split.emplace_back();
          piece.layer = p.layer;
          piece.region = p.region;
          piece.kind = p.kind;
          piece.path = order[p.layer]++;
          const auto first = std::ptrdiff_t(i), last = std::ptrdiff_t(j);
          piece.points.assign(p.points.begin() + first, p.points.begin() + last);
          piece.directions.assign(p.directions.begin() + first, p.directions.begin() + last);
          piece.flow.assign(p.flow.begin() + first, p.flow.begin() + last);
          piece.thickness.assign(p.thickness.begin() + first, p.thickness.begin() + last);
        } else if (j > i) {
          // One sample between left-out ones (or a path's end): no bead.
          leaveOut(p.points[i], j < m ? into[j] : into[i - 1]);
        }
        if (j < m)
          leaveOut(p.points[j], into[j]);
        i = j + 1;
      }
    }
    out.paths = std::move(split);
  }
  out.secondsBeadCheck = clock.seconds(); // the samples left out included

  std::vector<double> thicknesses;
  for (size_t n = 0; n < out.paths.size(); ++n) {
    const Toolpath& p = out.paths[n];
    out.samples += int64_t(p.points.size());
    out.length += p.length();
    out.extrusion += p.extrusion(h);
    for (size_t i = 1; i < p.thickness.size(); ++i)
      thicknesses.push_back(p.thickness[i]);
    if (p.kind == PassKind::Support) {
      ++out.supportPaths;
      out.supportLength += p.length();
    }
    if (p.kind == PassKind::GapFill || p.kind == PassKind::BareSpot) {
      ++out.gapFillPaths;
      out.gapFillLength += p.length();
    }
    for (size_t i = 0; i < p.points.size(); ++i)
      out.beyondTilt += p.directions[i].z() < lowestZ;
    for (size_t i = 0; i + 1 < p.directions.size(); ++i)
      out.maxOrientationStepDeg =
          std::max(out.maxOrientationStepDeg,
                   angleBetween(p.directions[i], p.directions[i + 1]) * 180.0 / kPi);
    if (n > 0) {
      ++out.jumps;
      out.jumpLength += (p.points.front() - out.paths[n - 1].points.back()).norm();
    }
  }

  if (!thicknesses.empty()) {
    std::sort(thicknesses.begin(), thicknesses.end());
    auto at = [&](double q) { return thicknesses[size_t(q * double(thicknesses.size() - 1))]; };
    out.thickness = {at(0.05), at(0.5), at(0.95), thicknesses.back(),
                     out.length > 0.0 ? out.extrusion / out.length : 0.0};
  }

  // Coverage: the fraction of each layer's area within half a width of its paths. Passes are
  // one width apart, so the points midway between them are at exactly half a width: 2 % of
  // slack keeps them covered whatever the rounding (a real bead spreads further still).
  std::vector<double> coveredArea(surfaces.layers.size(), 0.0);
  std::vector<int64_t> coverageSamples(surfaces.layers.size(), 0);
  std::vector<double> supportArea(surfaces.layers.size(), 0.0),
      supportCovered(surfaces.layers.size(), 0.0);
  double totalArea = 0.0;
  for (const WorkingSurface& s : surfaces.layers)
    totalArea += s.area;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, surfaces.layers.size(), 1),
      [&](const tbb::blocked_range<size_t>& r) {
        for (size_t l = r.begin(); l != r.end(); ++l) {
          std::vector<std::vector<Eigen::Vector3d>> lines;
          std::vector<std::vector<double>> flows;
          for (const Toolpath& p : out.paths)
            if (p.layer == surfaces.layers[l].index) {
              lines.push_back(p.points);
              flows.push_back(p.flow);
            }
          const int64_t budget = std::max<int64_t>(
              100, int64_t(3e5 * surfaces.layers[l].area / std::max(1e-12, totalArea)));
          coveredArea[l] = surfaces.layers[l].area * coverage(surfaces.layers[l].mesh, lines,
                                                              kCoverageRadius * width, budget,
                                                              &coverageSamples[l], &flows);
          const WorkingSurface& layer = surfaces.layers[l];
          if (!layer.support.empty()) {
            TriangleMesh support;
            support.vertices = layer.mesh.vertices;
            for (size_t t = 0; t < layer.mesh.triangles.size(); ++t)
              if (layer.support[t])
                support.triangles.push_back(layer.mesh.triangles[t]);
            supportArea[l] = support.area();
            const int64_t share = std::max<int64_t>(
                100, int64_t(double(budget) * supportArea[l] / std::max(1e-12, layer.area)));
            supportCovered[l] = supportArea[l] * coverage(support, lines, kCoverageRadius * width,
                                                          share, nullptr, &flows);
          }
        }
      });
  out.supportArea = std::accumulate(supportArea.begin(), supportArea.end(), 0.0);
  if (out.supportArea > 0.0)
    out.supportCoverage =
        std::accumulate(supportCovered.begin(), supportCovered.end(), 0.0) / out.supportArea;
  const double covered = std::accumulate(coveredArea.begin(), coveredArea.end(), 0.0);
  out.coverage = totalArea > 0.0 ? covered / totalArea : 1.0;
  out.coverageSamples = std::accumulate(coverageSamples.begin(), coverageSamples.end(), int64_t(0));
  out.secondsTotal = total.seconds();
  reportProgress(progress, 1.0);
  return out;
}

} // namespace accrete::core
