#pragma once

#include "accrete/core/convex_front.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace accrete::core {

// A convex hull that grows point by point (beneath-beyond with exact orientation predicates),
// for integer coordinates below 2^21 in magnitude (LatticeFrame's), whose facet planes are then
// exact up to rounding of the normalisation,
// for the convex front's frequent small updates: C_c = C(C_prev u L_c u T) adds one layer to
// the previous hull, and a shadow check tries a subset on a copy. Rebuilding such hulls from
// scratch with quickhull was measured to dominate the shadow checks.
class IncrementalHull {
public:
  // Adds p; returns true when the hull changed (p was outside it, or the hull had no volume).
  bool insert(const Eigen::Vector3d& p);
  void insert(const std::vector<Eigen::Vector3d>& points) {
    for (const Eigen::Vector3d& p : points)
      insert(p);
  }

  int dimension() const { return dimension_; }
  // max over facets of normal . p + offset (see ConvexPolyhedron::signedDistance).
  double signedDistance(const Eigen::Vector3d& p) const;
  bool isInside(const Eigen::Vector3d& p, double eps) const {
    return dimension_ == 3 && signedDistance(p) <= -eps;
  }
  // Definition 3 with a memory: `hint` names a facet to try first, and is updated to the facet
  // that proved p not inside, so that repeated tests of a point against growing copies of a
  // hull mostly cost one plane each.
  bool isInside(const Eigen::Vector3d& p, double eps, int32_t& hint) const;
  // The hull's vertices (in no particular order); all points so far while it has no volume.
  std::vector<Eigen::Vector3d> vertices() const;
  ConvexPolyhedron polyhedron() const;
  int64_t facetCount() const { return alive_; }

private:
  struct Facet {
    std::array<int32_t, 3> v;   // counter-clockwise seen from outside
    std::array<int32_t, 3> adj; // adj[e]: the facet across the edge v[e] -> v[e + 1]
    Eigen::Vector3d normal;     // unit, outward
    double offset;
    bool alive;
  };

  bool visible(const Facet& f, const Eigen::Vector3d& p) const;
  int32_t addFacet(int32_t a, int32_t b, int32_t c);
  bool buildSimplex();
  void compact();

  int dimension_ = -1;
  std::vector<Eigen::Vector3d> points_;
  std::vector<Facet> facets_;
  int64_t alive_ = 0;
  // Scratch for insert(): per facet, the insertion that last classified it.
  std::vector<uint32_t> visitStamp_;
  std::vector<uint8_t> visitVisible_;
  uint32_t stamp_ = 0;
};

} // namespace accrete::core
