#include "accrete/core/model_cells.h"

#include "accrete/core/geometry.h"

#include <algorithm>
#include <cmath>

namespace accrete::core {

ModelCells::ModelCells(const TriangleMesh& model, double cell) : cell_(cell) {
  if (model.triangles.empty() || !(cell > 0.0))
    return;
  const Eigen::AlignedBox3d box = model.bounds();
  // Two cells of margin: the grid's border is outside, and the flood below starts there.
  origin_ = box.min() - Eigen::Vector3d::Constant(2.0 * cell);
  dims_ = ((box.max() - origin_) / cell).array().floor().cast<int>() + 3;
  side_.assign(size_t(dims_.prod()), Inside);
  auto index = [&](int i, int j, int k) {
    return (size_t(k) * size_t(dims_.y()) + size_t(j)) * size_t(dims_.x()) + size_t(i);
  };
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * cell * (1.0 + 1e-6));
  for (const auto& t : model.triangles) {
    const Eigen::Vector3d& a = model.vertices[size_t(t[0])];
    const Eigen::Vector3d& b = model.vertices[size_t(t[1])];
    const Eigen::Vector3d& c = model.vertices[size_t(t[2])];
    const Eigen::Vector3i lo = cellOf(a.cwiseMin(b).cwiseMin(c));
    const Eigen::Vector3i hi = cellOf(a.cwiseMax(b).cwiseMax(c));
    for (int k = lo.z(); k <= hi.z(); ++k)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int i = lo.x(); i <= hi.x(); ++i) {
          // The cells the triangle meets, not all of its box: a large slanted face would mark
          // a block of cells it never reaches. Each closed cell a little larger, against the
          // test's rounding.
          uint8_t& s = side_[index(i, j, k)];
          if (s == Near)
            continue;
          const Eigen::Vector3d centre =
              origin_ + cell * (Eigen::Vector3d(i, j, k).array() + 0.5).matrix();
          if (triangleOverlapsBox(a - centre, b - centre, c - centre, half))
            s = Near;
        }
  }
  // Outside: the cells a path of face neighbours joins to the border without meeting a near
  // cell. Such a path runs through closed cells no triangle meets, so no triangle separates
  // its cells; the model is closed, so what no path reaches is inside.
  std::vector<Eigen::Vector3i> stack;
  auto visit = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= dims_.x() || j >= dims_.y() || k >= dims_.z())
      return;
    uint8_t& s = side_[index(i, j, k)];
    if (s != Inside)
      return;
    s = Outside;
    stack.emplace_back(i, j, k);
  };
  visit(0, 0, 0);
  while (!stack.empty()) {
    const Eigen::Vector3i c = stack.back();
    stack.pop_back();
    visit(c.x() - 1, c.y(), c.z());
    visit(c.x() + 1, c.y(), c.z());
    visit(c.x(), c.y() - 1, c.z());
    visit(c.x(), c.y() + 1, c.z());
    visit(c.x(), c.y(), c.z() - 1);
    visit(c.x(), c.y(), c.z() + 1);
  }
}

ModelCells::Side ModelCells::at(const Eigen::Vector3i& c) const {
  if ((c.array() < 0).any() || (c.array() >= dims_.array()).any())
    return Outside;
  return Side(side_[(size_t(c.z()) * size_t(dims_.y()) + size_t(c.y())) * size_t(dims_.x()) +
                    size_t(c.x())]);
}

ModelCells::Side ModelCells::side(const Eigen::Vector3d& p) const {
  return at(cellOf(p));
}

ModelCells::Side ModelCells::side(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) const {
  const Eigen::Vector3i lo = cellOf(a.cwiseMin(b).cwiseMin(c));
  const Eigen::Vector3i hi = cellOf(a.cwiseMax(b).cwiseMax(c));
  // The cells of a box not meeting a near cell are all on one side: face neighbours that are
  // not near are on the same side.
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i)
        if (at({i, j, k}) == Near)
          return Near;
  return at(lo);
}

} // namespace accrete::core
