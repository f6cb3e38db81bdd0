#pragma once

#include "accrete/core/voxel_grid.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace accrete::core {

// The half-space normal . x + offset <= 0, with a unit normal.
struct HalfSpace {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;

  double signedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

// A convex polyhedron, the hull of a point set: the convex front C(V u T) of §4.2.
class ConvexPolyhedron {
public:
  ConvexPolyhedron() = default;
  // CGAL's quickhull. Fewer than four affinely independent points give a polyhedron without
  // volume (dimension() < 3): nothing is inside it.
  static ConvexPolyhedron hullOf(const std::vector<Eigen::Vector3d>& points);
  // From a hull's boundary: outward triangles over the vertices (dimension 3), or the points of
  // a hull without volume and no triangles.
  static ConvexPolyhedron fromBoundary(int dimension, std::vector<Eigen::Vector3d> vertices,
                                       std::vector<std::array<int32_t, 3>> triangles);

  int dimension() const { return dimension_; }
  bool empty() const { return dimension_ < 0; }
  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }
  const std::vector<std::array<int32_t, 3>>& triangles() const { return triangles_; }
  // The distinct facet planes, outward.
  const std::vector<HalfSpace>& facets() const { return facets_; }

  // max over facets of normal . p + offset: <= 0 inside, and then minus the distance from p to
  // the boundary. O(facets).
  double signedDistance(const Eigen::Vector3d& p) const;
  // Definition 3: p is inside when it is in the polyhedron at least eps from its boundary.
  bool isInside(const Eigen::Vector3d& p, double eps) const {
    return dimension_ == 3 && signedDistance(p) <= -eps;
  }

private:
  int dimension_ = -1;
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<std::array<int32_t, 3>> triangles_;
  std::vector<HalfSpace> facets_;
};

// The voxel centres of a grid that lie inside (Definition 3) a convex polyhedron, as one range
// of k per column (i, j): O(1) membership and enumeration in the size of the answer, where the
// direct test costs O(facets) per voxel. It rasterizes the polyhedron shrunk by eps (the
// intersection of its facet half-spaces moved inwards by eps) at the column centres.
class InsideColumns {
public:
  InsideColumns() = default;
  // An answer that errs on the side of "inside" by at most 1e-6 w, so that a voxel it calls
  // not inside is never inside by the exact test.
  static InsideColumns build(const ConvexPolyhedron& hull, double eps, const VoxelGrid& grid);

  bool contains(const Eigen::Vector3i& cell) const {
    if (lo_.empty() || cell.x() < 0 || cell.y() < 0 || cell.x() >= nx_ || cell.y() >= ny_)
      return false;
    const size_t c = size_t(cell.x()) + size_t(nx_) * size_t(cell.y());
    return cell.z() >= lo_[c] && cell.z() <= hi_[c];
  }
  // Inclusive range [first, second] of k in column (i, j); empty when first > second.
  std::pair<int32_t, int32_t> range(int i, int j) const {
    if (lo_.empty())
      return {1, 0};
    const size_t c = size_t(i) + size_t(nx_) * size_t(j);
    return {lo_[c], hi_[c]};
  }
  bool emptyEverywhere() const { return lo_.empty(); }
  int64_t count() const;

  // How the last build went: by rasterizing the shrunk polyhedron, or column by column
  // against every facet when no point inside the shrunk polyhedron was found.
  bool rasterized() const { return rasterized_; }

private:
  int nx_ = 0, ny_ = 0;
  std::vector<int32_t> lo_, hi_;
  bool rasterized_ = false;
};

// Exact coordinates for hull computations on a grid: voxel centres become the integers
// 256 (2 ijk + 1) (units of w / 512 from the grid's origin) and other points are rounded to the
// same unit. Cross products of such coordinates are exact in double, so facet planes stay exact
// even for the slivers that coplanar voxel centres produce, and the exact orientation predicate
// sees true degeneracies as such. Distances in lattice units are 512 / w times those in mm.
struct LatticeFrame {
  explicit LatticeFrame(const VoxelGrid& grid);

  VoxelGrid grid;         // the same cells with origin 0 and width 512; no voxels
  Eigen::Vector3d origin; // the world grid's origin, mm
  double unitsPerMm = 1.0;

  static constexpr double kCellWidth = 512.0;
  Eigen::Vector3d centre(const Eigen::Vector3i& cell) const {
    return kCellWidth * (cell.cast<double>().array() + 0.5).matrix();
  }
  Eigen::Vector3d toLattice(const Eigen::Vector3d& world) const {
    return ((world - origin) * unitsPerMm).array().round().matrix();
  }
  Eigen::Vector3d toWorld(const Eigen::Vector3d& lattice) const {
    return origin + lattice / unitsPerMm;
  }
  double length(double mm) const { return mm * unitsPerMm; }
};

} // namespace accrete::core
