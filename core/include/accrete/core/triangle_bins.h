#pragma once

#include "accrete/core/mesh.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace accrete::core {

// Triangles in the cells of a uniform grid, each with a tag (a layer index), for the nearest
// point among those with a smaller tag: the material printed before a layer (§5.2, Fig. 15).
// Layers arrive one by one and are queried for every earlier one, which one CGAL AABB tree per
// layer would rebuild each time; the search is local (a few cells), as the layers are.
class TriangleBins {
public:
  explicit TriangleBins(double cell) : cell_(cell) {}

  void insert(const TriangleMesh& mesh, int32_t tag = 0);

  struct Nearest {
    double distance = std::numeric_limits<double>::infinity();
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    int32_t triangle = -1; // in insertion order
  };
  // The nearest point of a triangle with from <= tag < below, searched within `reach` cells of
  // p (at least two); distance infinity when there is none there. When the tags arrive in
  // increasing order, the triangles of a cell are searched from the first with tag `from`: a
  // query for the last few layers costs as much as with a structure holding only them.
  Nearest nearest(const Eigen::Vector3d& p, int32_t below = std::numeric_limits<int32_t>::max(),
                  int32_t from = std::numeric_limits<int32_t>::min(), int reach = 2) const;
  double distance(const Eigen::Vector3d& p, int32_t below = std::numeric_limits<int32_t>::max(),
                  int32_t from = std::numeric_limits<int32_t>::min()) const {
    return nearest(p, below, from).distance;
  }
  // Whether a triangle with from <= tag < below lies within `radius` of p: the first found
  // answers, which costs less than the nearest where most points have one near.
  bool within(const Eigen::Vector3d& p, double radius,
              int32_t below = std::numeric_limits<int32_t>::max(),
              int32_t from = std::numeric_limits<int32_t>::min()) const;
  const std::array<Eigen::Vector3d, 3>& corners(int32_t triangle) const {
    return entry(triangle).corners;
  }

private:
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  // The cells are a box of them that grows to hold every triangle inserted.
  void cover(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi);
  // Cell r of a box of `dims` cells, in x-fastest order.
  static int64_t linear(const Eigen::Vector3i& r, const Eigen::Vector3i& dims) {
    return r.x() + int64_t(dims.x()) * (r.y() + int64_t(dims.y()) * r.z());
  }
  int64_t index(const Eigen::Vector3i& c) const { return linear(c - lo_, dims_); }
  // A cell's triangles, each with its tag beside it: the search for a range of tags stays in
  // the cell's memory instead of reading every triangle it passes over.
  struct Item {
    int32_t tag, id;
  };
  const std::vector<Item>* cellAt(const Eigen::Vector3i& c) const {
    const Eigen::Vector3i r = c - lo_;
    if ((r.array() < 0).any() || (r.array() >= dims_.array()).any())
      return nullptr;
    const std::vector<Item>& items = cells_[size_t(linear(r, dims_))];
    return items.empty() ? nullptr : &items;
  }
  struct Entry {
    std::array<Eigen::Vector3d, 3> corners;
    std::array<double, 4> sphere; // centre and radius around the triangle
  };
  static constexpr int kBlockBits = 19;
  Entry& entry(int32_t id) { return blocks_[size_t(id) >> kBlockBits][size_t(id) & kBlockMask]; }
  const Entry& entry(int32_t id) const {
    return blocks_[size_t(id) >> kBlockBits][size_t(id) & kBlockMask];
  }
  static constexpr size_t kBlockMask = (size_t(1) << kBlockBits) - 1;

  double cell_;
  std::vector<std::unique_ptr<Entry[]>> blocks_; // the triangles in insertion order
  size_t size_ = 0;
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero(), dims_ = Eigen::Vector3i::Zero();
  std::vector<std::vector<Item>> cells_;
  bool increasing_ = true; // every tag at least the one before it
  int32_t lastTag_ = 0;    // the last inserted
};

} // namespace accrete::core
