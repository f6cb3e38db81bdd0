#include "accrete/core/triangle_bins.h"

#include "accrete/core/geometry.h"

#include <algorithm>
#include <cmath>

namespace accrete::core {

void TriangleBins::insert(const TriangleMesh& mesh, int32_t tag) {
  if (!tags_.empty() && tag < tags_.back())
    increasing_ = false;
  for (const auto& t : mesh.triangles) {
    const int32_t id = int32_t(corners_.size());
    corners_.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
    tags_.push_back(tag);
    const Eigen::Vector3d centre =
        (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
    double radius = 0.0;
    for (int c = 0; c < 3; ++c)
      radius = std::max(radius, (mesh.vertices[t[c]] - centre).norm());
    spheres_.push_back({centre.x(), centre.y(), centre.z(), radius});
    const Eigen::Vector3d lo =
        mesh.vertices[t[0]].cwiseMin(mesh.vertices[t[1]]).cwiseMin(mesh.vertices[t[2]]);
    const Eigen::Vector3d hi =
        mesh.vertices[t[0]].cwiseMax(mesh.vertices[t[1]]).cwiseMax(mesh.vertices[t[2]]);
    const Eigen::Vector3i c0 = cellOf(lo), c1 = cellOf(hi);
    for (int k = c0.z(); k <= c1.z(); ++k)
      for (int j = c0.y(); j <= c1.y(); ++j)
        for (int i = c0.x(); i <= c1.x(); ++i)
          bins_[key({i, j, k})].push_back(id);
  }
}

TriangleBins::Nearest TriangleBins::nearest(const Eigen::Vector3d& p, int32_t below,
                                            int32_t from) const {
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
    const std::vector<int32_t>* ids;
  };
  std::array<Cell, 125> cells;
  // The 27 cells around p first, then the ring around them only if nothing lies within a cell
  // (anything in that ring is at least one cell away). In each, the cells nearest p first, so
  // that the rest can be skipped once they are farther than the best found.
  for (int ring = 1; ring <= 2; ++ring) {
    size_t n = 0;
    for (int k = -ring; k <= ring; ++k)
      for (int j = -ring; j <= ring; ++j)
        for (int i = -ring; i <= ring; ++i) {
          if (ring == 2 && std::max({std::abs(i), std::abs(j), std::abs(k)}) < 2)
            continue;
          const auto it = bins_.find(key(c + Eigen::Vector3i(i, j, k)));
          if (it == bins_.end())
            continue;
          const double squared = (axis(i, u.x()) + axis(j, u.y()) + axis(k, u.z())) * cell_ * cell_;
          cells[n++] = {squared, &it->second};
        }
    std::sort(cells.begin(), cells.begin() + long(n),
              [](const Cell& a, const Cell& b) { return a.squared < b.squared; });
    for (size_t m = 0; m < n && cells[m].squared <= bestSquared; ++m) {
      const std::vector<int32_t>& ids = *cells[m].ids;
      // A cell's triangles are in insertion order, so in the order of their tags when these
      // increase.
      auto it = ids.begin();
      if (increasing_ && from > std::numeric_limits<int32_t>::min())
        it = std::partition_point(ids.begin(), ids.end(),
                                  [&](int32_t id) { return tags_[size_t(id)] < from; });
      for (; it != ids.end(); ++it) {
        const int32_t id = *it;
        const int32_t tag = tags_[size_t(id)];
        if (tag >= below) {
          if (increasing_)
            break;
          continue;
        }
        if (tag < from)
          continue;
        // Its bounding sphere first: most triangles of a cell are farther than the best.
        const std::array<double, 4>& sphere = spheres_[size_t(id)];
        const double centre = (p - Eigen::Vector3d(sphere[0], sphere[1], sphere[2])).squaredNorm();
        const double reach = sphere[3] + bestDistance;
        if (centre > reach * reach)
          continue;
        const auto& t = corners_[size_t(id)];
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

} // namespace accrete::core
