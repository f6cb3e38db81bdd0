#pragma once

// The beads a plan lays, as the verification models them, and a spatial index over them that
// answers "the nearest bead laid before time t" (t: the toolpaths.csv row a bead ends at) for a
// point or any shape with a lower bound of its distance to a box.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "accrete/core/working_surfaces.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace accrete::core {

// One bead: the segment of a tool-path between two samples. Its top is the tool-path itself
// (the nozzle rides on it), a flat ribbon `halfWidth` to either side; its body is a capsule of
// `radius` around the axis `radius` below the top along the printing direction.
struct Bead {
  Eigen::Vector3d top0, top1; // the tool-path segment
  Eigen::Vector3d across;     // unit, across the bead within its top
  Eigen::Vector3d axis0, axis1;
  double halfWidth = 0.5, radius = 0.5;
  double halfLength = 0.0;      // of the axis
  int32_t time = 0;             // the row it ends at
  int32_t layer = 0;            // its toolpaths.csv layer
  int32_t path = 0;             // its path's index over the whole plan
  float arc0 = 0.f, arc1 = 0.f; // arc length along its path at its ends, mm

  // Distance from p to the ribbon: exact, the ribbon being a rectangle.
  double topDistance(const Eigen::Vector3d& p) const;
  Eigen::AlignedBox3d bounds() const;
};

// A cell's bounds as the searches take them.
struct NodeBox {
  Eigen::Vector3d centre, half; // half the sizes
  double radius;                // half the diagonal
  Eigen::AlignedBox3d box() const { return {centre - half, centre + half}; }
};

class BeadIndex {
public:
  BeadIndex() = default;
  // `beads` ordered by time; `cell` is the finest cell's width (mm).
  BeadIndex(std::vector<Bead> beads, double cell);

  const std::vector<Bead>& beads() const { return beads_; }
  bool empty() const { return beads_.empty(); }
  // Holds every bead (empty without any).
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }

  // Visits the beads with time in [from, to) of the cells that `lower` (a lower bound of the
  // distance from the query to anything in a NodeBox) does not put at or beyond `bound()`;
  // bound() is read again as the search goes, so that a nearest search can shrink it from its
  // visit, and a search whose bound() turns -infinity ends. With NearestFirst the nearer cells
  // are searched first (worth it when the bound shrinks).
  template <bool NearestFirst, class Lower, class Bound, class Visit>
  void search(int32_t from, int32_t to, const Lower& lower, const Bound& bound,
              const Visit& visit) const;

private:
  // A cell: the first and last time of what it holds, and the box of its beads (they may reach
  // beyond it) as centre, half sizes and half diagonal; together, so that a search reads one
  // record a cell.
  struct Cell {
    int32_t minTime = std::numeric_limits<int32_t>::max(), maxTime = -1;
    std::array<float, 7> box{};
  };
  struct Level {
    Eigen::Vector3i dims = Eigen::Vector3i::Zero();
    std::vector<Cell> cells;
    int64_t index(int x, int y, int z) const { return (int64_t(z) * dims.y() + y) * dims.x() + x; }
  };
  std::vector<Bead> beads_;
  Eigen::AlignedBox3d bounds_;
  std::vector<Level> levels_;      // 0: the finest
  std::vector<int32_t> cellStart_; // level 0: where each cell's beads begin in cellBeads_
  std::vector<int32_t> cellBeads_; // bead indices, each cell's in time order
};

// The width a bead has to fill: half a path width `w` to either side of it, less where a bead
// of rows [from, to) (its layer) lies beside it nearer than its own half-width allows (the
// bead's own path next to it along the path does not count), or than the layer's boundary
// (`walls`) allows. `axis` is the printing direction over the segment.
double freeWidth(const BeadIndex& index, const Bead& own, const Eigen::Vector3d& axis, int32_t from,
                 int32_t to, double w, const BeadIndex* walls = nullptr);

// The room left on one side of a bead by a neighbour whose segment lies `distance` from its
// middle and whose half-width is `halfWidth` (a wall: 0), capped at `room` (what the side had).
inline double roomBeside(double room, double distance, double halfWidth) {
  return std::min(room, std::max(0.0, distance - halfWidth));
}

// What freeWidth measures against: each bead of rows [from, to) of `index` that lies beside
// `own` nearer than `w`, with the distance from own's middle to its segment and the side it
// lies on (0: along own.across, 1: against it), as visit(bead, distance, side). Which beads
// these are depends on the segments alone, not on any bead's width.
template <class Visit>
void visitBeside(const BeadIndex& index, const Bead& own, const Eigen::Vector3d& axis, int32_t from,
                 int32_t to, double w, const Visit& visit);

// The layers' boundaries as beads of no width for freeWidth's `walls`: each edge at the first
// row of its layer (`firstRow`, -1 for a layer without rows: left out), on no path.
BeadIndex wallIndex(const std::vector<BoundaryEdge>& edges,
                    const std::function<int32_t(int32_t layer)>& firstRow, double cell);

template <bool NearestFirst, class Lower, class Bound, class Visit>
void BeadIndex::search(int32_t from, int32_t to, const Lower& lower, const Bound& bound,
                       const Visit& visit) const {
  if (levels_.empty() || from >= to)
    return;
  struct Node {
    int32_t level;
    Eigen::Vector3i cell;
    double lower;
  };
  // Depth first: at most 8 nodes a level wait, and the top level's.
  constexpr size_t kStack = 8 * 40;
  std::array<Node, kStack> stack;
  size_t size = 0;
  auto consider = [&](int level, const Eigen::Vector3i& c) {
    const Level& l = levels_[size_t(level)];
    const Cell& cell = l.cells[size_t(l.index(c.x(), c.y(), c.z()))];
    if (cell.minTime >= to || cell.maxTime < from)
      return;
    const std::array<float, 7>& b = cell.box;
    const NodeBox box{{b[0], b[1], b[2]}, {b[3], b[4], b[5]}, b[6]};
    const double d = lower(box);
    if (d < bound() && size < kStack)
      stack[size++] = {level, c, d};
  };
  auto order = [&](size_t begin) {
    if constexpr (NearestFirst)
      std::sort(stack.begin() + long(begin), stack.begin() + long(size),
                [](const Node& a, const Node& b) { return a.lower > b.lower; });
  };
  const Level& top = levels_.back();
  for (int z = 0; z < top.dims.z(); ++z)
    for (int y = 0; y < top.dims.y(); ++y)
      for (int x = 0; x < top.dims.x(); ++x)
        consider(int(levels_.size()) - 1, {x, y, z});
  order(0);
  while (size > 0) {
    const Node n = stack[--size];
    if (!(n.lower < bound()))
      continue;
    if (n.level == 0) {
      const Level& l = levels_[0];
      const int64_t i = l.index(n.cell.x(), n.cell.y(), n.cell.z());
      const int32_t* begin = cellBeads_.data() + cellStart_[size_t(i)];
      const int32_t* end = cellBeads_.data() + cellStart_[size_t(i) + 1];
      for (const int32_t* b = begin; b != end; ++b) {
        const Bead& bead = beads_[size_t(*b)];
        if (bead.time < from)
          continue;
        if (bead.time >= to)
          break;
        visit(bead);
        if (!(bound() > -std::numeric_limits<double>::infinity()))
          return;
      }
      continue;
    }
    const size_t begin = size;
    const Level& below = levels_[size_t(n.level) - 1];
    for (int dz = 0; dz < 2; ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const Eigen::Vector3i c(2 * n.cell.x() + dx, 2 * n.cell.y() + dy, 2 * n.cell.z() + dz);
          if ((c.array() < below.dims.array()).all())
            consider(n.level - 1, c);
        }
    order(begin);
  }
}

template <class Visit>
void visitBeside(const BeadIndex& index, const Bead& own, const Eigen::Vector3d& axis, int32_t from,
                 int32_t to, double w, const Visit& visit) {
  const Eigen::Vector3d mid = 0.5 * (own.top0 + own.top1);
  const auto beside = [&](const Bead& b) {
    // Its own segment, and its path's next to it along the path, are not beside it.
    if (b.time == own.time ||
        (b.path == own.path &&
         std::min(std::abs(b.arc1 - own.arc0), std::abs(b.arc0 - own.arc1)) < 1.5 * w) ||
        (b.path == own.path && b.arc0 < own.arc1 && b.arc1 > own.arc0))
      return;
    const Eigen::Vector3d ab = b.top1 - b.top0;
    const double k =
        std::clamp((mid - b.top0).dot(ab) / std::max(1e-300, ab.squaredNorm()), 0.0, 1.0);
    const Eigen::Vector3d offset = b.top0 + k * ab - mid;
    const double d = offset.norm();
    if (d >= w || std::abs(offset.dot(axis)) > 0.5 * w)
      return;
    const double side = offset.dot(own.across);
    if (std::abs(side) < 0.5 * d)
      return; // ahead or behind, not beside
    visit(b, d, side > 0.0 ? 0 : 1);
  };
  index.search<false>(
      from, to, [&](const NodeBox& box) { return box.box().exteriorDistance(mid); },
      [&] { return w; }, beside);
}

} // namespace accrete::core
