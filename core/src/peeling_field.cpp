#include "accrete/core/peeling_field.h"

#include "accrete/core/convex_front.h"
#include "accrete/core/errors.h"
#include "accrete/core/resources.h"
#include "accrete/core/voxel_neighbors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <deque>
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

namespace {

enum PeelState : uint8_t { kPeeled = 0, kSheet = 1, kRemaining = 2 };

// Fig. 6(a): peeling a sheet can cut what remains into pieces that no longer rest on the
// platform. Grown back in inverse order, such a piece is reachable only through the sheet
// that cut it off, so the growth would stall on it and then cross it in many thin layers.
// Puts back into `state` the fewest sheet voxels that reconnect every piece to the voxels on
// the platform (a 0-1 breadth-first search where sheet voxels cost one), unless that would
// put back the whole sheet. Returns how many voxels were put back.
int64_t keepGrounded(const VoxelGrid& grid, const std::vector<int32_t>& remaining,
                     std::vector<uint8_t>& state, std::vector<int32_t>& scratch) {
  constexpr int32_t kUnseen = -1;
  std::vector<int32_t>& reached = scratch; // per voxel: kUnseen, or the search's parent
  for (int32_t v : remaining)
    reached[size_t(v)] = kUnseen;
  // Fast path: what remains all rests on the platform.
  std::vector<int32_t> stack;
  for (int32_t v : remaining)
    if (state[size_t(v)] == kRemaining && grid.voxels[v].z() == 0) {
      reached[size_t(v)] = v;
      stack.push_back(v);
    }
  int64_t grounded = int64_t(stack.size()), left = 0, sheet = 0;
  while (!stack.empty()) {
    const int32_t v = stack.back();
    stack.pop_back();
    forEachStableNeighbor(grid, v, [&](int32_t n) {
      if (state[size_t(n)] == kRemaining && reached[size_t(n)] == kUnseen) {
        reached[size_t(n)] = v;
        ++grounded;
        stack.push_back(n);
      }
    });
  }
  for (int32_t v : remaining) {
    left += state[size_t(v)] == kRemaining;
    sheet += state[size_t(v)] == kSheet;
  }
  if (grounded == left)
    return 0;

  // The cheapest way from the platform to every voxel, through what remains (free) and the
  // sheet (one per voxel).
  std::vector<int32_t> cost(size_t(grid.size()), std::numeric_limits<int32_t>::max());
  std::vector<int32_t> parent(size_t(grid.size()), kUnseen);
  std::deque<int32_t> queue;
  for (int32_t v : remaining)
    if (grid.voxels[v].z() == 0) {
      cost[size_t(v)] = state[size_t(v)] == kSheet ? 1 : 0;
      parent[size_t(v)] = v;
      if (cost[size_t(v)] == 0)
        queue.push_front(v);
      else
        queue.push_back(v);
    }
  while (!queue.empty()) {
    const int32_t v = queue.front();
    queue.pop_front();
    forEachStableNeighbor(grid, v, [&](int32_t n) {
      if (state[size_t(n)] == kPeeled)
        return;
      const int32_t step = state[size_t(n)] == kSheet ? 1 : 0;
      if (cost[size_t(v)] + step < cost[size_t(n)]) {
        cost[size_t(n)] = cost[size_t(v)] + step;
        parent[size_t(n)] = v;
        if (step == 0)
          queue.push_front(n);
        else
          queue.push_back(n);
      }
    });
  }

  // Each piece, from its voxel cheapest to reach, is tied back along the search's parents.
  std::vector<int32_t> keep;
  std::vector<uint8_t> tied(size_t(grid.size()), 0);
  for (int32_t v : remaining)
    if (state[size_t(v)] == kRemaining && reached[size_t(v)] != kUnseen)
      tied[size_t(v)] = 1;
  for (int32_t seed : remaining) {
    if (state[size_t(seed)] != kRemaining || tied[size_t(seed)])
      continue;
    // The piece of `seed`, and its voxel with the cheapest way down.
    std::vector<int32_t> piece{seed};
    tied[size_t(seed)] = 2;
    int32_t best = seed;
    for (size_t n = 0; n < piece.size(); ++n) {
      const int32_t v = piece[n];
      if (cost[size_t(v)] < cost[size_t(best)] ||
          (cost[size_t(v)] == cost[size_t(best)] && v < best))
        best = v;
      forEachStableNeighbor(grid, v, [&](int32_t u) {
        if (state[size_t(u)] == kRemaining && !tied[size_t(u)]) {
          tied[size_t(u)] = 2;
          piece.push_back(u);
        }
      });
    }
    if (cost[size_t(best)] == std::numeric_limits<int32_t>::max())
      continue; // not connected to the platform even through the sheet
    for (int32_t v = best; tied[size_t(v)] != 1;) {
      if (state[size_t(v)] == kSheet)
        keep.push_back(v);
      tied[size_t(v)] = 1;
      if (parent[size_t(v)] == v)
        break;
      v = parent[size_t(v)];
    }
    for (int32_t v : piece)
      tied[size_t(v)] = 1;
  }
  std::sort(keep.begin(), keep.end());
  keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  if (int64_t(keep.size()) >= sheet)
    return 0; // the sheet would not move: peel it whole
  for (int32_t v : keep)
    state[size_t(v)] = kRemaining;
  return int64_t(keep.size());
}

} // namespace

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
  std::vector<uint8_t> state(size_t(grid.size()), kRemaining);
  std::vector<int32_t> scratch(size_t(grid.size()), -1);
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
    for (size_t n = 0; n < remaining.size(); ++n)
      state[size_t(remaining[n])] = kept[n] ? kRemaining : kSheet;
    if (options.keepGrounded)
      field.keptGrounded += keepGrounded(grid, remaining, state, scratch);
    std::vector<int32_t> next;
    for (int32_t v : remaining) {
      if (state[size_t(v)] == kRemaining) {
        next.push_back(v);
      } else {
        field.peel[size_t(v)] = sheet;
        state[size_t(v)] = kPeeled;
      }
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
