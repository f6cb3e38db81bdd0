#include "accrete/core/peeling_field.h"

#include "accrete/core/convex_front.h"
#include "accrete/core/errors.h"
#include "accrete/core/resources.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

namespace accrete::core {

std::vector<int32_t> hullCandidates(const VoxelGrid& grid, const std::vector<int32_t>& members) {
  // A few voxels are cheaper to hand over whole than to sort by line.
  if (members.size() <= 256)
    return members;
  const int nx = grid.dims.x(), ny = grid.dims.y(), nz = grid.dims.z();
  constexpr int32_t kNone = -1;
  // Per line: the members with the smallest and largest coordinate along it.
  std::vector<int32_t> zFirst(size_t(nx) * ny, kNone), zLast(size_t(nx) * ny, kNone);
  std::vector<int32_t> yFirst(size_t(nx) * nz, kNone), yLast(size_t(nx) * nz, kNone);
  std::vector<int32_t> xFirst(size_t(ny) * nz, kNone), xLast(size_t(ny) * nz, kNone);
  for (int32_t v : members) {
    const Eigen::Vector3i& c = grid.voxels[v];
    const size_t zl = size_t(c.x()) + size_t(nx) * c.y();
    const size_t yl = size_t(c.x()) + size_t(nx) * c.z();
    const size_t xl = size_t(c.y()) + size_t(ny) * c.z();
    if (zFirst[zl] == kNone || c.z() < grid.voxels[zFirst[zl]].z())
      zFirst[zl] = v;
    if (zLast[zl] == kNone || c.z() > grid.voxels[zLast[zl]].z())
      zLast[zl] = v;
    if (yFirst[yl] == kNone || c.y() < grid.voxels[yFirst[yl]].y())
      yFirst[yl] = v;
    if (yLast[yl] == kNone || c.y() > grid.voxels[yLast[yl]].y())
      yLast[yl] = v;
    if (xFirst[xl] == kNone || c.x() < grid.voxels[xFirst[xl]].x())
      xFirst[xl] = v;
    if (xLast[xl] == kNone || c.x() > grid.voxels[xLast[xl]].x())
      xLast[xl] = v;
  }
  std::vector<int32_t> picked;
  for (const std::vector<int32_t>* lines : {&zFirst, &zLast, &yFirst, &yLast, &xFirst, &xLast})
    for (int32_t v : *lines)
      if (v != kNone)
        picked.push_back(v);
  std::sort(picked.begin(), picked.end());
  picked.erase(std::unique(picked.begin(), picked.end()), picked.end());
  return picked;
}

PeelingField computePeelingField(const VoxelGrid& grid, const Platform& platform,
                                 const PeelingOptions& options, Progress* progress) {
  Stopwatch clock;
  const double eps = options.epsilon >= 0.0 ? options.epsilon : 0.5 * grid.width;
  const LatticeFrame frame(grid);
  std::vector<Eigen::Vector3d> plate;
  for (const Eigen::Vector2d& p : platform.outline)
    for (double z : {grid.origin.z(), grid.origin.z() - platform.thickness})
      plate.push_back(frame.toLattice({p.x(), p.y(), z}));
  PeelingField field;
  field.peel.assign(size_t(grid.size()), 0);
  std::vector<int32_t> remaining(size_t(grid.size()));
  for (int32_t v = 0; v < int32_t(grid.size()); ++v)
    remaining[size_t(v)] = v;
  const double total = double(std::max<int64_t>(1, grid.size()));

  std::vector<uint8_t> kept;
  while (!remaining.empty()) {
    const int32_t sheet = ++field.sheets;
    std::vector<Eigen::Vector3d> points = plate;
    for (int32_t v : hullCandidates(grid, remaining))
      points.push_back(frame.centre(grid.voxels[v]));
    const ConvexPolyhedron hull = ConvexPolyhedron::hullOf(points);
    ++field.hulls;
    const InsideColumns inside = InsideColumns::build(hull, frame.length(eps), frame.grid);
    kept.assign(remaining.size(), 0);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, remaining.size(), 4096),
                      [&](const tbb::blocked_range<size_t>& r) {
                        for (size_t n = r.begin(); n != r.end(); ++n)
                          kept[n] = inside.contains(grid.voxels[remaining[n]]) ? 1 : 0;
                      });
    std::vector<int32_t> next;
    for (size_t n = 0; n < remaining.size(); ++n) {
      if (kept[n])
        next.push_back(remaining[n]);
      else
        field.peel[size_t(remaining[n])] = sheet;
    }
    // The hull's vertices are voxel centres on its boundary, so every sheet peels something.
    ACCRETE_ASSERT(next.size() < remaining.size(), "a peel removes at least the hull's vertices");
    remaining = std::move(next);
    reportProgress(progress, 1.0 - double(remaining.size()) / total);
  }

  field.inverse.resize(field.peel.size());
  for (size_t v = 0; v < field.peel.size(); ++v)
    field.inverse[v] = 1 + field.sheets - field.peel[v];
  field.seconds = clock.seconds();
  return field;
}

} // namespace accrete::core
