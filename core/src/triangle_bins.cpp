#include "accrete/core/triangle_bins.h"

#include "accrete/core/geometry.h"

#include <algorithm>
#include <cmath>

namespace accrete::core {

void TriangleBins::insert(const TriangleMesh& mesh, int32_t tag) {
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

TriangleBins::Nearest TriangleBins::nearest(const Eigen::Vector3d& p, int32_t below) const {
  const Eigen::Vector3i c = cellOf(p);
  Nearest best;
  double bestSquared = std::numeric_limits<double>::infinity();
  // The 27 cells around p first: anything farther is at least one cell away.
  for (int ring = 1; ring <= 2; ++ring) {
    for (int k = -ring; k <= ring; ++k)
      for (int j = -ring; j <= ring; ++j)
        for (int i = -ring; i <= ring; ++i) {
          if (ring == 2 && std::max({std::abs(i), std::abs(j), std::abs(k)}) < 2)
            continue;
          const auto it = bins_.find(key(c + Eigen::Vector3i(i, j, k)));
          if (it == bins_.end())
            continue;
          for (int32_t id : it->second) {
            if (tags_[size_t(id)] >= below)
              continue;
            // Its bounding sphere first: most triangles of a cell are farther than the best.
            const std::array<double, 4>& sphere = spheres_[size_t(id)];
            const double centre = (p - Eigen::Vector3d(sphere[0], sphere[1], sphere[2])).norm();
            if (centre > sphere[3] && (centre - sphere[3]) * (centre - sphere[3]) > bestSquared)
              continue;
            const auto& t = corners_[size_t(id)];
            const Eigen::Vector3d q = closestPointOnTriangle(p, t[0], t[1], t[2]);
            const double d = (q - p).squaredNorm();
            // Ties go to the first inserted, whatever the order of the cells.
            if (d < bestSquared || (d == bestSquared && id < best.triangle)) {
              bestSquared = d;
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
