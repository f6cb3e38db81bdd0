#include "accrete/core/voxelization.h"

#include "accrete/core/errors.h"
#include "accrete/core/geometry.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>

namespace accrete::core {

namespace {

enum CellState : uint8_t {
  kBoundary = VoxelGrid::Boundary,
  kInterior = VoxelGrid::Interior,
  kNearSurface = 4, // interior cell whose centre lies within the hollow distance
};

void markCell(std::vector<uint8_t>& state, int64_t cell, uint8_t bits) {
  std::atomic_ref<uint8_t>(state[cell]).fetch_or(bits, std::memory_order_relaxed);
}

// --- Ray parity along z with a watertight fill rule ---

// Edge function of p against the edge u -> v, evaluated in a canonical vertex order so that two
// triangles sharing an edge get exactly opposite values and agree on points lying on it.
double edgeFunction(const Eigen::Vector2d& u, const Eigen::Vector2d& v, const Eigen::Vector2d& p) {
  const bool canonical = u.x() < v.x() || (u.x() == v.x() && u.y() < v.y());
  const Eigen::Vector2d& s = canonical ? u : v;
  const Eigen::Vector2d& t = canonical ? v : u;
  const double value = (t.x() - s.x()) * (p.y() - s.y()) - (t.y() - s.y()) * (p.x() - s.x());
  return canonical ? value : -value;
}

// Top-left rule for an edge of a counter-clockwise triangle: the owner of points on the edge.
bool ownsEdge(const Eigen::Vector2d& d) {
  return d.y() < 0.0 || (d.y() == 0.0 && d.x() < 0.0);
}

struct Crossing {
  int32_t column; // i
  double z;
  int8_t winding; // +1 entering the solid going up, -1 leaving it
  bool operator<(const Crossing& o) const {
    return std::tie(column, z, winding) < std::tie(o.column, o.z, o.winding);
  }
};

std::string withThousands(int64_t n) {
  std::string digits = std::to_string(n);
  for (int pos = static_cast<int>(digits.size()) - 3; pos > 0; pos -= 3)
    digits.insert(static_cast<size_t>(pos), ",");
  return digits;
}

[[noreturn]] void refuseSize(int64_t voxels, bool estimated, const VoxelizeOptions& options) {
  // The count grows as 1/w^3: suggest the width that brings it under the limit, with headroom.
  const double factor = std::cbrt(double(voxels) / double(options.maxVoxels)) * 1.1;
  char suggestion[96];
  if (options.voxelWidth)
    std::snprintf(suggestion, sizeof suggestion, "use a larger voxel, e.g. --voxel %.2f",
                  std::ceil(*options.voxelWidth * factor * 100.0) / 100.0);
  else
    std::snprintf(suggestion, sizeof suggestion, "use a larger nozzle, e.g. --nozzle %.1f",
                  std::ceil(options.nozzle * factor * 10.0) / 10.0);
  throw Error(std::string(estimated ? "about " : "") + withThousands(voxels) +
              " voxels exceed the limit of " + withThousands(options.maxVoxels) +
              " (--max-voxels); " + suggestion);
}

} // namespace

VoxelGrid computeVoxelization(const TriangleMesh& mesh, const VoxelizeOptions& options,
                              Progress* progress) {
  const double w = options.width();
  if (!(w > 0.0) || !std::isfinite(w))
    throw Error(options.voxelWidth ? "--voxel must be a positive number of millimetres"
                                   : "--nozzle must be a positive number of millimetres");
  if (options.hollow && (!(*options.hollow > 0.0) || !std::isfinite(*options.hollow)))
    throw Error("--hollow must be a positive number of millimetres");
  if (options.maxVoxels <= 0)
    throw Error("--max-voxels must be positive");
  ACCRETE_ASSERT(!mesh.triangles.empty(), "voxelizing an empty mesh");

  const Eigen::AlignedBox3d box = mesh.bounds();
  const Eigen::Vector3d size = box.sizes();
  VoxelGrid grid;
  grid.width = w;
  for (int a = 0; a < 3; ++a) {
    // A side that is a whole number of voxels up to rounding gets exactly that many.
    const double cells = std::max(1.0, std::ceil(size[a] / w - 1e-9));
    if (cells > 1e6)
      refuseSize(int64_t(1e18), true, options);
    grid.dims[a] = static_cast<int>(cells);
  }
  // Centred in x and y (a symmetric part gives a symmetric grid), bottom face on the platform.
  grid.origin.head<2>() = box.center().head<2>() - 0.5 * w * grid.dims.head<2>().cast<double>();
  grid.origin.z() = box.min().z();

  // Refuse early, before allocating, from the volume and a shell of boundary voxels.
  const double volume = std::abs(mesh.signedVolume());
  const double area = mesh.area();
  double estimate = volume / (w * w * w);
  if (options.hollow)
    estimate = std::min(estimate, area * *options.hollow / (w * w * w));
  estimate += area / (w * w);
  if (estimate > 8.0 * double(options.maxVoxels))
    refuseSize(static_cast<int64_t>(estimate), true, options);
  const int64_t cells = grid.cellCount();
  if (cells > std::max<int64_t>(10 * options.maxVoxels, 64'000'000))
    refuseSize(static_cast<int64_t>(std::max(estimate, double(cells) / 10.0)), true, options);

  const int nx = grid.dims.x(), ny = grid.dims.y(), nz = grid.dims.z();
  const Eigen::Vector3d origin = grid.origin;
  std::vector<uint8_t> state(static_cast<size_t>(cells), 0);
  const int64_t triangleCount = static_cast<int64_t>(mesh.triangles.size());
  auto clampCell = [](double x, int n) {
    return static_cast<int>(std::clamp(std::floor(x), 0.0, double(n - 1)));
  };

  // 1. Cubes meeting the surface. The box is shrunk by a hair so that a face lying exactly on a
  //    cell boundary does not pull in the empty neighbour: the cube must overlap, not touch.
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * w * (1.0 - 1e-9));
  std::atomic<int64_t> done{0};
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, triangleCount, 1024),
                    [&](const tbb::blocked_range<int64_t>& range) {
                      for (int64_t t = range.begin(); t != range.end(); ++t) {
                        const auto& f = mesh.triangles[t];
                        const Eigen::Vector3d& a = mesh.vertices[f[0]];
                        const Eigen::Vector3d& b = mesh.vertices[f[1]];
                        const Eigen::Vector3d& c = mesh.vertices[f[2]];
                        const Eigen::Vector3d lo = (a.cwiseMin(b).cwiseMin(c) - origin) / w;
                        const Eigen::Vector3d hi = (a.cwiseMax(b).cwiseMax(c) - origin) / w;
                        const int i0 = clampCell(lo.x(), nx), i1 = clampCell(hi.x(), nx);
                        const int j0 = clampCell(lo.y(), ny), j1 = clampCell(hi.y(), ny);
                        const int k0 = clampCell(lo.z(), nz), k1 = clampCell(hi.z(), nz);
                        for (int k = k0; k <= k1; ++k)
                          for (int j = j0; j <= j1; ++j)
                            for (int i = i0; i <= i1; ++i) {
                              const Eigen::Vector3i cell(i, j, k);
                              const Eigen::Vector3d centre = grid.cellCenter(cell);
                              if (triangleOverlapsBox(a - centre, b - centre, c - centre, half))
                                markCell(state, grid.linearIndex(cell), kBoundary);
                            }
                      }
                      const int64_t n = done.fetch_add(range.size()) + range.size();
                      reportProgress(progress, 0.4 * double(n) / double(triangleCount));
                    });

  // 2. Centres inside: one ray along +z per column of centres, the winding number summed over
  //    the crossings below each centre. Triangles are binned by the rows of columns they span.
  struct Projected {
    Eigen::Vector2d p[3];
    double z[3];
    double sign; // orientation of the projection: +1 counter-clockwise
    int i0, i1;
  };
  std::vector<Projected> projected;
  std::vector<std::vector<int32_t>> rows(static_cast<size_t>(ny));
  for (int64_t t = 0; t < triangleCount; ++t) {
    const auto& f = mesh.triangles[t];
    Projected pr;
    for (int c = 0; c < 3; ++c) {
      pr.p[c] = mesh.vertices[f[c]].head<2>();
      pr.z[c] = mesh.vertices[f[c]].z();
    }
    const double area2 = edgeFunction(pr.p[0], pr.p[1], pr.p[2]);
    if (area2 == 0.0)
      continue; // vertical: contributes no crossing
    pr.sign = area2 > 0.0 ? 1.0 : -1.0;
    const Eigen::Vector2d lo =
        (pr.p[0].cwiseMin(pr.p[1]).cwiseMin(pr.p[2]) - origin.head<2>()) / w -
        Eigen::Vector2d::Constant(0.5);
    const Eigen::Vector2d hi =
        (pr.p[0].cwiseMax(pr.p[1]).cwiseMax(pr.p[2]) - origin.head<2>()) / w -
        Eigen::Vector2d::Constant(0.5);
    pr.i0 = std::max(0, static_cast<int>(std::ceil(lo.x())));
    pr.i1 = std::min(nx - 1, static_cast<int>(std::floor(hi.x())));
    const int j0 = std::max(0, static_cast<int>(std::ceil(lo.y())));
    const int j1 = std::min(ny - 1, static_cast<int>(std::floor(hi.y())));
    if (pr.i0 > pr.i1 || j0 > j1)
      continue;
    const int32_t id = static_cast<int32_t>(projected.size());
    projected.push_back(pr);
    for (int j = j0; j <= j1; ++j)
      rows[j].push_back(id);
  }
  done = 0;
  tbb::parallel_for(tbb::blocked_range<int>(0, ny, 4), [&](const tbb::blocked_range<int>& range) {
    std::vector<Crossing> crossings;
    for (int j = range.begin(); j != range.end(); ++j) {
      crossings.clear();
      const double y = origin.y() + (j + 0.5) * w;
      for (int32_t id : rows[j]) {
        const Projected& pr = projected[id];
        for (int i = pr.i0; i <= pr.i1; ++i) {
          const Eigen::Vector2d q(origin.x() + (i + 0.5) * w, y);
          double e[3];
          bool inside = true;
          for (int c = 0; c < 3 && inside; ++c) {
            const Eigen::Vector2d& u = pr.p[(c + 1) % 3];
            const Eigen::Vector2d& v = pr.p[(c + 2) % 3];
            e[c] = pr.sign * edgeFunction(u, v, q); // opposite vertex c
            inside = e[c] > 0.0 || (e[c] == 0.0 && ownsEdge(pr.sign * (v - u)));
          }
          if (!inside)
            continue;
          const double sum = e[0] + e[1] + e[2];
          const double z =
              sum > 0.0 ? (e[0] * pr.z[0] + e[1] * pr.z[1] + e[2] * pr.z[2]) / sum : pr.z[0];
          // The projection's orientation is the sign of the normal's z: facing down, entering.
          crossings.push_back({i, z, static_cast<int8_t>(pr.sign < 0 ? 1 : -1)});
        }
      }
      std::sort(crossings.begin(), crossings.end());
      for (size_t s = 0; s < crossings.size();) {
        const int32_t i = crossings[s].column;
        int winding = 0;
        for (; s < crossings.size() && crossings[s].column == i; ++s) {
          winding += crossings[s].winding;
          if (winding == 0 || s + 1 >= crossings.size() || crossings[s + 1].column != i)
            continue;
          // Centres strictly between this crossing and the next are inside.
          const double za = crossings[s].z, zb = crossings[s + 1].z;
          const int k0 = std::max(0, static_cast<int>(std::floor((za - origin.z()) / w - 0.5)) + 1);
          const int k1 =
              std::min(nz - 1, static_cast<int>(std::ceil((zb - origin.z()) / w - 0.5)) - 1);
          for (int k = k0; k <= k1; ++k)
            state[grid.linearIndex({i, j, k})] |= kInterior;
        }
      }
    }
    const int64_t n = done.fetch_add(range.size()) + range.size();
    reportProgress(progress, 0.4 + 0.4 * double(n) / double(ny));
  });

  // 3. Hollowing: interior cubes are kept only when their centre is within the distance.
  if (options.hollow) {
    const double h = *options.hollow;
    done = 0;
    tbb::parallel_for(
        tbb::blocked_range<int64_t>(0, triangleCount, 256),
        [&](const tbb::blocked_range<int64_t>& range) {
          for (int64_t t = range.begin(); t != range.end(); ++t) {
            const auto& f = mesh.triangles[t];
            const Eigen::Vector3d& a = mesh.vertices[f[0]];
            const Eigen::Vector3d& b = mesh.vertices[f[1]];
            const Eigen::Vector3d& c = mesh.vertices[f[2]];
            const Eigen::Vector3d centroid = (a + b + c) / 3.0;
            const double radius =
                std::sqrt(std::max({(a - centroid).squaredNorm(), (b - centroid).squaredNorm(),
                                    (c - centroid).squaredNorm()}));
            const Eigen::Vector3d lo =
                (a.cwiseMin(b).cwiseMin(c).array() - h - origin.array()) / w - 0.5;
            const Eigen::Vector3d hi =
                (a.cwiseMax(b).cwiseMax(c).array() + h - origin.array()) / w - 0.5;
            const int i0 = std::max(0, int(std::ceil(lo.x()))),
                      i1 = std::min(nx - 1, int(std::floor(hi.x())));
            const int j0 = std::max(0, int(std::ceil(lo.y()))),
                      j1 = std::min(ny - 1, int(std::floor(hi.y())));
            const int k0 = std::max(0, int(std::ceil(lo.z()))),
                      k1 = std::min(nz - 1, int(std::floor(hi.z())));
            for (int k = k0; k <= k1; ++k)
              for (int j = j0; j <= j1; ++j)
                for (int i = i0; i <= i1; ++i) {
                  const int64_t cell = grid.linearIndex({i, j, k});
                  const uint8_t s =
                      std::atomic_ref<uint8_t>(state[cell]).load(std::memory_order_relaxed);
                  if (s != kInterior)
                    continue; // empty, on the surface, or already kept
                  const Eigen::Vector3d p = grid.cellCenter({i, j, k});
                  const double toCentroid = (p - centroid).norm();
                  if (toCentroid - radius > h)
                    continue;
                  if (toCentroid + radius <= h || squaredDistanceToTriangle(p, a, b, c) <= h * h)
                    markCell(state, cell, kNearSurface);
                }
          }
          const int64_t n = done.fetch_add(range.size()) + range.size();
          reportProgress(progress, 0.8 + 0.15 * double(n) / double(triangleCount));
        });
  }

  // 4. Collect the voxels in cell order.
  const auto keep = [&](uint8_t s) {
    if (s & kBoundary)
      return true;
    return options.hollow ? (s & kNearSurface) != 0 : (s & kInterior) != 0;
  };
  int64_t count = 0;
  for (uint8_t s : state)
    count += keep(s) ? 1 : 0;
  if (count > options.maxVoxels)
    refuseSize(count, false, options);
  checkCancel(progress);

  grid.voxels.reserve(static_cast<size_t>(count));
  grid.flags.reserve(static_cast<size_t>(count));
  grid.cellToVoxel.assign(static_cast<size_t>(cells), -1);
  int64_t cell = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i, ++cell) {
        const uint8_t s = state[cell];
        if (!keep(s))
          continue;
        grid.cellToVoxel[cell] = static_cast<int32_t>(grid.voxels.size());
        grid.voxels.emplace_back(i, j, k);
        grid.flags.push_back(s & (kBoundary | kInterior));
      }
  reportProgress(progress, 1.0);
  return grid;
}

std::vector<Eigen::Vector3i> padCells(const VoxelGrid& grid, double height,
                                      const std::optional<Eigen::Vector2d>& plate) {
  std::vector<Eigen::Vector3i> cells;
  if (!(height > 0.0))
    return cells;
  const Eigen::Vector3i d = grid.dims;
  for (int j = 0; j < d.y(); ++j)
    for (int i = 0; i < d.x(); ++i) {
      int lowest = 0;
      while (lowest < d.z() && grid.voxelAt(Eigen::Vector3i(i, j, lowest)) < 0)
        ++lowest;
      if (lowest == 0 || lowest == d.z() || lowest * grid.width > height + 1e-9)
        continue;
      if (plate) {
        const Eigen::Vector3d c = grid.cellCenter(Eigen::Vector3i(i, j, 0));
        if (std::abs(c.x()) > 0.5 * plate->x() || std::abs(c.y()) > 0.5 * plate->y())
          continue;
      }
      for (int k = 0; k < lowest; ++k)
        cells.emplace_back(i, j, k);
    }
  return cells;
}

} // namespace accrete::core
