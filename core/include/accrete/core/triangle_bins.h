#pragma once

#include "accrete/core/mesh.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <limits>
#include <unordered_map>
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
  // The nearest point of a triangle with from <= tag < below, searched within two cells of p;
  // distance infinity when there is none there. When the tags arrive in increasing order, the
  // triangles of a cell are searched from the first with tag `from`: a query for the last few
  // layers costs as much as with a structure holding only them.
  Nearest nearest(const Eigen::Vector3d& p, int32_t below = std::numeric_limits<int32_t>::max(),
                  int32_t from = std::numeric_limits<int32_t>::min()) const;
  double distance(const Eigen::Vector3d& p, int32_t below = std::numeric_limits<int32_t>::max(),
                  int32_t from = std::numeric_limits<int32_t>::min()) const {
    return nearest(p, below, from).distance;
  }
  const std::array<Eigen::Vector3d, 3>& corners(int32_t triangle) const {
    return corners_[size_t(triangle)];
  }

private:
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  static int64_t key(const Eigen::Vector3i& c) {
    return (int64_t(c.x()) & 0x1FFFFF) | ((int64_t(c.y()) & 0x1FFFFF) << 21) |
           ((int64_t(c.z()) & 0x1FFFFF) << 42);
  }
  double cell_;
  std::vector<std::array<Eigen::Vector3d, 3>> corners_;
  std::vector<int32_t> tags_;
  std::vector<std::array<double, 4>> spheres_; // per triangle: centre and radius around it
  std::unordered_map<int64_t, std::vector<int32_t>> bins_;
  bool increasing_ = true; // every tag at least the one before it
};

} // namespace accrete::core
