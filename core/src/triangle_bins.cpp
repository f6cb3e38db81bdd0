#include "accrete/core/triangle_bins.h"

#include "accrete/core/errors.h"
#include "accrete/core/geometry.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace accrete::core {

void TriangleBins::insert(const TriangleMesh& mesh, int32_t tag) {
  const size_t first = size_, count = mesh.triangles.size();
  if (count == 0)
    return;
  if (size_ > 0 && tag < lastTag_)
    increasing_ = false;
  lastTag_ = tag;
  if (first + count > size_t(std::numeric_limits<int32_t>::max()))
    throw Error("too many triangles to search");
  // In blocks that never move: a part's layers hold millions of triangles, and a vector of them
  // would copy them into fresh pages every time it grows. A block (55 MB, touched only as it
  // fills) is above what malloc keeps in its heap, so that freeing them returns the memory.
  while (blocks_.size() << kBlockBits < first + count)
    blocks_.emplace_back(new Entry[size_t(1) << kBlockBits]);
  size_ = first + count;
  // Each triangle's corners, bounding sphere and the cells its box meets, in parallel; then the
  // (cell, triangle) pairs sorted, so that the cells are filled in the order they lie in memory.
  // The pairs are distinct, so their order is the same in any schedule, and a cell's triangles
  // stay in insertion order.
  std::vector<std::array<Eigen::Vector3i, 2>> box(count);
  std::vector<size_t> pairs(count + 1, 0);
  tbb::parallel_for(size_t(0), count, [&](size_t n) {
    const auto& t = mesh.triangles[n];
    const Eigen::Vector3d& a = mesh.vertices[size_t(t[0])];
    const Eigen::Vector3d& b = mesh.vertices[size_t(t[1])];
    const Eigen::Vector3d& c = mesh.vertices[size_t(t[2])];
    Entry& e = entry(int32_t(first + n));
    e.corners = {a, b, c};
    const Eigen::Vector3d centre = (a + b + c) / 3.0;
    const double radius = std::max({(a - centre).norm(), (b - centre).norm(), (c - centre).norm()});
    e.sphere = {centre.x(), centre.y(), centre.z(), radius};
    box[n] = {cellOf(a.cwiseMin(b).cwiseMin(c)), cellOf(a.cwiseMax(b).cwiseMax(c))};
    pairs[n + 1] = size_t((box[n][1] - box[n][0] + Eigen::Vector3i::Ones()).prod());
  });
  Eigen::Vector3i lo = box[0][0], hi = box[0][1];
  for (size_t n = 0; n < count; ++n) {
    pairs[n + 1] += pairs[n];
    lo = lo.cwiseMin(box[n][0]);
    hi = hi.cwiseMax(box[n][1]);
  }
  cover(lo, hi);
  std::vector<std::pair<int64_t, int32_t>> cellOfTriangle(pairs[count]);
  tbb::parallel_for(size_t(0), count, [&](size_t n) {
    size_t at = pairs[n];
    const auto& [c0, c1] = box[n];
    for (int k = c0.z(); k <= c1.z(); ++k)
      for (int j = c0.y(); j <= c1.y(); ++j)
        for (int i = c0.x(); i <= c1.x(); ++i)
          cellOfTriangle[at++] = {index({i, j, k}), int32_t(first + n)};
  });
  tbb::parallel_sort(cellOfTriangle.begin(), cellOfTriangle.end());
  for (const auto& [cell, id] : cellOfTriangle)
    cells_[size_t(cell)].push_back({tag, id});
}

void TriangleBins::cover(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) {
  const Eigen::Vector3i top = lo_ + dims_ - Eigen::Vector3i::Ones();
  if (!cells_.empty() && (lo.array() >= lo_.array()).all() && (hi.array() <= top.array()).all())
    return;
  // Grown by a quarter on each side it grows to, so that a part built up layer by layer moves
  // its cells a few times, not once per layer.
  Eigen::Vector3i from = lo, to = hi;
  if (!cells_.empty()) {
    from = lo.cwiseMin(lo_);
    to = hi.cwiseMax(top);
    const Eigen::Vector3i margin = (to - from + Eigen::Vector3i::Ones()) / 4;
    for (int a = 0; a < 3; ++a) {
      if (from[a] < lo_[a])
        from[a] -= margin[a];
      if (to[a] > top[a])
        to[a] += margin[a];
    }
  }
  const Eigen::Vector3i dims = to - from + Eigen::Vector3i::Ones();
  if (dims.cast<double>().prod() > 1e8)
    throw Error("the layers span too many cells to search (" + std::to_string(dims.x()) + " x " +
                std::to_string(dims.y()) + " x " + std::to_string(dims.z()) + ")");
  std::vector<std::vector<Item>> cells(size_t(dims.cast<int64_t>().prod()));
  for (int k = 0; k < dims_.z(); ++k)
    for (int j = 0; j < dims_.y(); ++j)
      for (int i = 0; i < dims_.x(); ++i) {
        const Eigen::Vector3i r(i, j, k);
        cells[size_t(linear(lo_ + r - from, dims))] = std::move(cells_[size_t(linear(r, dims_))]);
      }
  cells_ = std::move(cells);
  lo_ = from;
  dims_ = dims;
}

TriangleBins::Nearest TriangleBins::nearest(const Eigen::Vector3d& p, int32_t below, int32_t from,
                                            int reach) const {
  const Eigen::Vector3d scaled = p / cell_;
  const Eigen::Vector3i c = scaled.array().floor().cast<int>();
  const Eigen::Vector3d u = scaled - c.cast<double>(); // p within its cell, in [0, 1)
  // Squared distance from p to the cell at offset o along one axis, in cells.
  auto axis = [](int o, double x) {
    const double d = o > 0 ? double(o) - x : o < 0 ? x + double(-o) - 1.0 : 0.0;
    return d * d;
  };
  Nearest best;
  double bestSquared = std::numeric_limits<double>::infinity();
  double bestDistance = bestSquared;
  struct Cell {
    double squared; // from p, mm^2
    const std::vector<Item>* items;
  };
  std::array<Cell, 125> near; // rings 1 and 2
  std::vector<Cell> farther;  // a ring beyond, when asked for
  // The 27 cells around p first, then the ring around them only if nothing lies within a cell
  // (anything in that ring is at least one cell away). In each, the cells nearest p first, so
  // that the rest can be skipped once they are farther than the best found.
  for (int ring = 1; ring <= std::max(2, reach); ++ring) {
    if (ring > 2)
      farther.resize(size_t((2 * ring + 1) * (2 * ring + 1) * (2 * ring + 1)));
    Cell* cells = ring <= 2 ? near.data() : farther.data();
    size_t n = 0;
    for (int k = -ring; k <= ring; ++k)
      for (int j = -ring; j <= ring; ++j)
        for (int i = -ring; i <= ring; ++i) {
          if (ring >= 2 && std::max({std::abs(i), std::abs(j), std::abs(k)}) < ring)
            continue;
          const std::vector<Item>* items = cellAt(c + Eigen::Vector3i(i, j, k));
          if (!items)
            continue;
          const double squared = (axis(i, u.x()) + axis(j, u.y()) + axis(k, u.z())) * cell_ * cell_;
          cells[n++] = {squared, items};
        }
    std::sort(cells, cells + n, [](const Cell& a, const Cell& b) { return a.squared < b.squared; });
    for (size_t m = 0; m < n && cells[m].squared <= bestSquared; ++m) {
      const std::vector<Item>& items = *cells[m].items;
      // A cell's triangles are in insertion order, so in the order of their tags when these
      // increase.
      auto it = items.begin();
      if (increasing_ && from > std::numeric_limits<int32_t>::min())
        it = std::partition_point(items.begin(), items.end(),
                                  [&](const Item& item) { return item.tag < from; });
      for (; it != items.end(); ++it) {
        const auto [tag, id] = *it;
        if (tag >= below) {
          if (increasing_)
            break;
          continue;
        }
        if (tag < from)
          continue;
        // Its bounding sphere first: most triangles of a cell are farther than the best.
        const Entry& e = entry(id);
        const std::array<double, 4>& sphere = e.sphere;
        const double centre = (p - Eigen::Vector3d(sphere[0], sphere[1], sphere[2])).squaredNorm();
        const double reach = sphere[3] + bestDistance;
        if (centre > reach * reach)
          continue;
        const auto& t = e.corners;
        const Eigen::Vector3d q = closestPointOnTriangle(p, t[0], t[1], t[2]);
        const double d = (q - p).squaredNorm();
        // Ties go to the first inserted, whatever the order of the cells.
        if (d < bestSquared || (d == bestSquared && id < best.triangle)) {
          bestSquared = d;
          bestDistance = std::sqrt(d);
          best.point = q;
          best.triangle = id;
        }
      }
    }
    if (bestSquared <= cell_ * cell_ * ring * ring)
      break;
  }
  best.distance = std::sqrt(bestSquared);
  return best;
}

bool TriangleBins::within(const Eigen::Vector3d& p, double radius, int32_t below,
                          int32_t from) const {
  const double r2 = radius * radius;
  const Eigen::Vector3i lo = cellOf(p - Eigen::Vector3d::Constant(radius));
  const Eigen::Vector3i hi = cellOf(p + Eigen::Vector3d::Constant(radius));
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i) {
        const std::vector<Item>* items = cellAt(Eigen::Vector3i(i, j, k));
        if (!items)
          continue;
        auto it = items->begin();
        if (increasing_ && from > std::numeric_limits<int32_t>::min())
          it = std::partition_point(items->begin(), items->end(),
                                    [&](const Item& item) { return item.tag < from; });
        for (; it != items->end(); ++it) {
          if (it->tag >= below) {
            if (increasing_)
              break;
            continue;
          }
          if (it->tag < from)
            continue;
          const Entry& e = entry(it->id);
          const std::array<double, 4>& sphere = e.sphere;
          const double centre = (p - Eigen::Vector3d(sphere[0], sphere[1], sphere[2])).norm();
          if (centre > sphere[3] + radius)
            continue;
          if ((closestPointOnTriangle(p, e.corners[0], e.corners[1], e.corners[2]) - p)
                  .squaredNorm() <= r2)
            return true;
        }
      }
  return false;
}

} // namespace accrete::core
