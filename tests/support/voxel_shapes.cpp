#include "voxel_shapes.h"

#include "accrete/core/convex_front.h"
#include "accrete/core/peeling_field.h"
#include "accrete/core/voxel_neighbors.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace accrete::test {

core::VoxelGrid gridOf(const Eigen::Vector3i& dims, double w,
                       const std::function<bool(const Eigen::Vector3d&)>& inside) {
  core::VoxelGrid g;
  g.width = w;
  g.dims = dims;
  g.origin = Eigen::Vector3d(-0.5 * w * dims.x(), -0.5 * w * dims.y(), 0.0);
  g.cellToVoxel.assign(size_t(g.cellCount()), -1);
  for (int k = 0; k < dims.z(); ++k)
    for (int j = 0; j < dims.y(); ++j)
      for (int i = 0; i < dims.x(); ++i) {
        const Eigen::Vector3i c(i, j, k);
        if (!inside(g.cellCenter(c)))
          continue;
        g.cellToVoxel[size_t(g.linearIndex(c))] = int32_t(g.voxels.size());
        g.voxels.push_back(c);
        g.flags.push_back(core::VoxelGrid::Interior);
      }
  return g;
}

core::Platform plateUnder(const core::VoxelGrid& grid, double margin) {
  // Monotone chain over the bottom cells' corners grown by the margin.
  std::vector<Eigen::Vector2d> points;
  const double h = 0.5 * grid.width + margin;
  for (int32_t v = 0; v < int32_t(grid.size()) && grid.voxels[v].z() == 0; ++v) {
    const Eigen::Vector2d c = grid.center(v).head<2>();
    for (double dx : {-h, h})
      for (double dy : {-h, h})
        points.push_back(c + Eigen::Vector2d(dx, dy));
  }
  std::sort(points.begin(), points.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0)
      --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i]) <= 0)
      --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  core::Platform p;
  p.outline = hull;
  p.margin = margin;
  return p;
}

namespace {

bool inBox(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

Eigen::Vector3i dimsFor(const Eigen::Vector3d& size, double w) {
  return (size / w).array().ceil().cast<int>();
}

} // namespace

core::VoxelGrid archGrid(double w) {
  return gridOf(dimsFor({30, 8, 22}, w), w, [](const Eigen::Vector3d& p) {
    return inBox(p, {-15, -4, 0}, {15, 4, 22}) && !inBox(p, {-9, -5, -1}, {9, 5, 15});
  });
}

core::VoxelGrid tGrid(double w) {
  return gridOf(dimsFor({26, 26, 22}, w), w, [](const Eigen::Vector3d& p) {
    return inBox(p, {-3, -3, 0}, {3, 3, 16}) || inBox(p, {-13, -13, 16}, {13, 13, 20});
  });
}

core::VoxelGrid hookGrid(double w) {
  return gridOf(dimsFor({34, 8, 28}, w), w, [](const Eigen::Vector3d& p) {
    return inBox(p, {-17, -4, 0}, {-11, 4, 28}) || // column
           inBox(p, {-17, -4, 22}, {17, 4, 28}) || // arm
           inBox(p, {11, -4, 8}, {17, 4, 28});     // tip hanging down
  });
}

core::VoxelGrid torusGrid(double w) {
  // Major radius 10, minor 3.5, axis along y, lowest point on the platform.
  return gridOf(dimsFor({28, 8, 28}, w), w, [](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - Eigen::Vector3d(0, 0, 13.5);
    const double r = std::hypot(q.x(), q.z()) - 10.0;
    return r * r + q.y() * q.y() <= 3.5 * 3.5;
  });
}

core::VoxelGrid hollowSphereGrid(double w) {
  return gridOf(dimsFor({24, 24, 24}, w), w, [](const Eigen::Vector3d& p) {
    const double r = (p - Eigen::Vector3d(0, 0, 12)).norm();
    return r <= 12.0 && r >= 8.5;
  });
}

core::VoxelGrid cavityBoxGrid(double w) {
  return gridOf(dimsFor({20, 16, 16}, w), w, [](const Eigen::Vector3d& p) {
    return inBox(p, {-10, -8, 0}, {10, 8, 16}) && (p - Eigen::Vector3d(0, 0, 8)).norm() > 4.5;
  });
}

std::string supportFreeViolation(const core::VoxelGrid& grid, const std::vector<int32_t>& layer) {
  for (int32_t v = 0; v < int32_t(grid.size()); ++v) {
    const int32_t t = layer[size_t(v)];
    if (t == 1 && grid.voxels[v].z() != 0)
      return "voxel " + std::to_string(v) + " is in layer 1 but not on the platform";
    if (t <= 1)
      continue;
    bool supported = false;
    core::forEachStableNeighbor(
        grid, v, [&](int32_t n) { supported |= layer[size_t(n)] > 0 && layer[size_t(n)] < t; });
    if (!supported) {
      std::ostringstream out;
      out << "voxel " << v << " (" << grid.voxels[v].transpose() << ") of layer " << t
          << " rests on nothing printed before it";
      return out.str();
    }
  }
  return "";
}

std::string accessibilityViolation(const core::VoxelGrid& grid, const core::Platform& platform,
                                   const std::vector<int32_t>& layer, double eps) {
  const core::LatticeFrame frame(grid);
  const int32_t layers = layer.empty() ? 0 : *std::max_element(layer.begin(), layer.end());
  std::vector<std::vector<int32_t>> byLayer(size_t(layers) + 1);
  for (int32_t v = 0; v < int32_t(grid.size()); ++v)
    byLayer[size_t(layer[size_t(v)])].push_back(v);
  std::vector<int32_t> printed;
  for (int32_t t = 2; t <= layers; ++t) {
    printed.insert(printed.end(), byLayer[size_t(t) - 1].begin(), byLayer[size_t(t) - 1].end());
    std::vector<Eigen::Vector3d> points;
    for (const Eigen::Vector2d& p : platform.outline)
      points.push_back(frame.toLattice({p.x(), p.y(), grid.origin.z()}));
    for (int32_t v : core::hullCandidates(grid, printed))
      points.push_back(frame.centre(grid.voxels[v]));
    const core::ConvexPolyhedron hull = core::ConvexPolyhedron::hullOf(points);
    for (int32_t v : byLayer[size_t(t)])
      if (hull.isInside(frame.centre(grid.voxels[v]), frame.length(eps))) {
        std::ostringstream out;
        out << "voxel " << v << " (" << grid.voxels[v].transpose() << ") of layer " << t << " is "
            << -hull.signedDistance(frame.centre(grid.voxels[v])) / frame.unitsPerMm
            << " mm inside the front of the layers before it";
        return out.str();
      }
  }
  return "";
}

} // namespace accrete::test
