#include "bead_index.h"

#include <cmath>

namespace accrete::core {

double Bead::topDistance(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = top1 - top0;
  const double length = d.norm();
  const Eigen::Vector3d r = p - top0;
  const double along = length > 0.0 ? std::clamp(r.dot(d) / length, 0.0, length) : 0.0;
  const double side = std::clamp(r.dot(across), -halfWidth, halfWidth);
  const Eigen::Vector3d nearest =
      top0 + (length > 0.0 ? Eigen::Vector3d(d * (along / length)) : Eigen::Vector3d::Zero()) +
      side * across;
  return (p - nearest).norm();
}

Eigen::AlignedBox3d Bead::bounds() const {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& p : {top0, top1}) {
    box.extend(p + halfWidth * across);
    box.extend(p - halfWidth * across);
  }
  const Eigen::Vector3d r = Eigen::Vector3d::Constant(radius);
  box.extend(Eigen::AlignedBox3d(axis0 - r, axis0 + r));
  box.extend(Eigen::AlignedBox3d(axis1 - r, axis1 + r));
  return box;
}

BeadIndex::BeadIndex(std::vector<Bead> beads, double cell) : beads_(std::move(beads)) {
  if (beads_.empty())
    return;
  std::vector<Eigen::AlignedBox3d> bounds(beads_.size());
  Eigen::AlignedBox3d all;
  for (size_t b = 0; b < beads_.size(); ++b) {
    bounds[b] = beads_[b].bounds();
    all.extend(bounds[b]);
  }
  bounds_ = all;
  const Eigen::Vector3d origin = all.min();
  Level finest;
  finest.dims =
      ((all.max() - origin) / cell).array().floor().cast<int>().matrix() + Eigen::Vector3i::Ones();
  const int64_t cells = int64_t(finest.dims.x()) * finest.dims.y() * finest.dims.z();
  auto cellOf = [&](const Eigen::Vector3d& p) {
    return ((p - origin) / cell)
        .array()
        .floor()
        .cast<int>()
        .max(0)
        .min(finest.dims.array() - 1)
        .matrix()
        .eval();
  };
  // Each bead goes into the one cell that holds its box's centre (a loose grid: the cell's box
  // grows to hold its beads); counted first, then filled in time order.
  cellStart_.assign(size_t(cells) + 1, 0);
  std::vector<int64_t> home(beads_.size());
  for (size_t b = 0; b < beads_.size(); ++b) {
    const Eigen::Vector3i c = cellOf(bounds[b].center());
    home[b] = finest.index(c.x(), c.y(), c.z());
    ++cellStart_[size_t(home[b]) + 1];
  }
  for (int64_t i = 0; i < cells; ++i)
    cellStart_[size_t(i) + 1] += cellStart_[size_t(i)];
  cellBeads_.resize(beads_.size());
  std::vector<int32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
  finest.cells.assign(size_t(cells), Cell());
  std::vector<Eigen::AlignedBox3d> boxes(static_cast<size_t>(cells));
  for (size_t b = 0; b < beads_.size(); ++b) {
    const size_t i = size_t(home[b]);
    cellBeads_[size_t(fill[i]++)] = int32_t(b);
    finest.cells[i].minTime = std::min(finest.cells[i].minTime, beads_[b].time);
    finest.cells[i].maxTime = std::max(finest.cells[i].maxTime, beads_[b].time);
    boxes[i].extend(bounds[b]);
  }
  // Stored as centre, half sizes and half diagonal, in floats rounded outwards.
  auto store = [](std::vector<Eigen::AlignedBox3d>& from, Level& into) {
    for (size_t i = 0; i < from.size(); ++i) {
      if (from[i].isEmpty())
        continue;
      const Eigen::Vector3d c = from[i].center(), h = 0.5 * from[i].sizes();
      const Eigen::Vector3f cf = c.cast<float>();
      const Eigen::Vector3f hf =
          (h + (c - cf.cast<double>()).cwiseAbs()).cast<float>() * 1.000001f +
          Eigen::Vector3f::Constant(1e-6f);
      into.cells[i].box = {cf.x(), cf.y(), cf.z(), hf.x(), hf.y(), hf.z(), hf.norm() * 1.000001f};
    }
  };
  store(boxes, finest);
  levels_.push_back(std::move(finest));
  // Coarser levels, each cell over 2 x 2 x 2 of the one below, up to a few cells.
  while (levels_.back().dims.maxCoeff() > 2) {
    const Level& below = levels_.back();
    Level up;
    up.dims = (below.dims + Eigen::Vector3i::Ones()) / 2;
    const int64_t n = int64_t(up.dims.x()) * up.dims.y() * up.dims.z();
    up.cells.assign(size_t(n), Cell());
    std::vector<Eigen::AlignedBox3d> upBoxes(static_cast<size_t>(n));
    for (int z = 0; z < below.dims.z(); ++z)
      for (int y = 0; y < below.dims.y(); ++y)
        for (int x = 0; x < below.dims.x(); ++x) {
          const size_t from = size_t(below.index(x, y, z)),
                       to = size_t(up.index(x / 2, y / 2, z / 2));
          const Cell& child = below.cells[from];
          up.cells[to].minTime = std::min(up.cells[to].minTime, child.minTime);
          up.cells[to].maxTime = std::max(up.cells[to].maxTime, child.maxTime);
          if (child.maxTime >= 0) {
            const std::array<float, 7>& b = child.box;
            const Eigen::Vector3d c(b[0], b[1], b[2]), h(b[3], b[4], b[5]);
            upBoxes[to].extend(Eigen::AlignedBox3d(c - h, c + h));
          }
        }
    store(upBoxes, up);
    levels_.push_back(std::move(up));
  }
}

double freeWidth(const BeadIndex& index, const Bead& own, const Eigen::Vector3d& axis, int32_t from,
                 int32_t to, double w, const BeadIndex* walls) {
  double free[2] = {0.5 * w, 0.5 * w};
  const auto narrow = [&](const Bead& b, double d, int side) {
    free[side] = roomBeside(free[side], d, b.halfWidth);
  };
  visitBeside(index, own, axis, from, to, w, narrow);
  if (walls)
    visitBeside(*walls, own, axis, from, to, w, narrow);
  return free[0] + free[1];
}

BeadIndex wallIndex(const std::vector<BoundaryEdge>& edges,
                    const std::function<int32_t(int32_t layer)>& firstRow, double cell) {
  std::vector<Bead> walls;
  for (const BoundaryEdge& e : edges) {
    const int32_t row = firstRow(e.layer);
    const Eigen::Vector3d d = e.b - e.a;
    if (row < 0 || !(d.norm() > 1e-12))
      continue;
    Bead b;
    b.top0 = b.axis0 = e.a;
    b.top1 = b.axis1 = e.b;
    b.across = d.normalized().unitOrthogonal();
    b.halfWidth = b.radius = 0.0;
    b.time = row;
    b.layer = e.layer;
    b.path = -1;
    walls.push_back(b);
  }
  std::stable_sort(walls.begin(), walls.end(),
                   [](const Bead& a, const Bead& b) { return a.time < b.time; });
  return BeadIndex(std::move(walls), cell);
}

} // namespace accrete::core
