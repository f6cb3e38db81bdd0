#include "accrete/core/convex_front.h"
#include "accrete/core/incremental_hull.h"

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

using namespace accrete;

namespace {

core::VoxelGrid emptyGrid(const Eigen::Vector3i& dims, double w) {
  core::VoxelGrid g;
  g.width = w;
  g.dims = dims;
  g.origin = Eigen::Vector3d(-0.5 * w * dims.x(), -0.5 * w * dims.y(), 0.0);
  g.cellToVoxel.assign(size_t(g.cellCount()), -1);
  return g;
}

// Every cell's centre: InsideColumns against the direct test of Definition 3. The columns may
// call a centre inside up to 2e-6 w early (they err towards inside), never late.
void expectAgreement(const core::ConvexPolyhedron& hull, double eps, const core::VoxelGrid& g) {
  const core::InsideColumns columns = core::InsideColumns::build(hull, eps, g);
  int64_t inside = 0;
  for (int k = 0; k < g.dims.z(); ++k)
    for (int j = 0; j < g.dims.y(); ++j)
      for (int i = 0; i < g.dims.x(); ++i) {
        const Eigen::Vector3i c(i, j, k);
        const double d = hull.dimension() == 3 ? hull.signedDistance(g.cellCenter(c)) : 1.0;
        if (columns.contains(c)) {
          ++inside;
          EXPECT_LE(d, -eps + 2e-6 * g.width) << c.transpose();
        } else {
          EXPECT_GT(d, -eps) << c.transpose();
        }
      }
  EXPECT_EQ(inside, columns.count());
}

} // namespace

TEST(ConvexFront, HullOfACubeHasSixFacetPlanes) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        points.emplace_back(i, j, k);
  const core::ConvexPolyhedron hull = core::ConvexPolyhedron::hullOf(points);
  EXPECT_EQ(hull.dimension(), 3);
  EXPECT_EQ(hull.facets().size(), 6u); // coplanar triangles merged
  EXPECT_DOUBLE_EQ(hull.signedDistance({1.5, 1.5, 1.5}), -1.5);
  EXPECT_DOUBLE_EQ(hull.signedDistance({1.5, 1.5, 4.0}), 1.0);
  EXPECT_TRUE(hull.isInside({1.5, 1.5, 1.5}, 1.5));
  EXPECT_FALSE(hull.isInside({1.5, 1.5, 1.5}, 1.6));
  EXPECT_FALSE(hull.isInside({0.0, 1.5, 1.5}, 0.0 + 1e-12));
}

TEST(ConvexFront, FlatOrEmptyHullHasNothingInside) {
  const core::ConvexPolyhedron flat =
      core::ConvexPolyhedron::hullOf({{0, 0, 0}, {5, 0, 0}, {0, 5, 0}, {5, 5, 0}});
  EXPECT_EQ(flat.dimension(), 2);
  EXPECT_FALSE(flat.isInside({1, 1, 0}, 0.0));
  const core::VoxelGrid g = emptyGrid({8, 8, 4}, 1.0);
  EXPECT_TRUE(core::InsideColumns::build(flat, 0.5, g).emptyEverywhere());
  EXPECT_EQ(core::ConvexPolyhedron::hullOf({}).dimension(), -1);
}

TEST(ConvexFront, ColumnsAgreeWithTheDirectTestOnLatticeHulls) {
  std::mt19937 rng(5);
  const core::VoxelGrid g = emptyGrid({24, 20, 22}, 0.8);
  for (int trial = 0; trial < 12; ++trial) {
    // Random lattice centres in a random box: the degenerate, many-coplanar hulls of voxels.
    std::vector<Eigen::Vector3d> points;
    std::uniform_int_distribution<int> ci(0, 23), cj(0, 19), ck(0, 21);
    const int n = 4 + trial * 9;
    for (int p = 0; p < n; ++p)
      points.push_back(g.cellCenter({ci(rng), cj(rng), ck(rng)}));
    const core::ConvexPolyhedron hull = core::ConvexPolyhedron::hullOf(points);
    for (double eps : {0.0, 0.4, 0.8, 1.7})
      expectAgreement(hull, eps, g);
  }
}

TEST(ConvexFront, ColumnsAgreeOnGeneralHullsAndThinSlabs) {
  std::mt19937 rng(11);
  const core::VoxelGrid g = emptyGrid({20, 20, 20}, 1.0);
  std::uniform_real_distribution<double> u(-9.0, 9.0), z(0.0, 19.0);
  for (int trial = 0; trial < 8; ++trial) {
    std::vector<Eigen::Vector3d> points;
    for (int p = 0; p < 30; ++p)
      points.emplace_back(u(rng), u(rng), z(rng));
    expectAgreement(core::ConvexPolyhedron::hullOf(points), 0.5, g);
  }
  // A slab 0.9 thick has nothing 0.5 inside; one 1.1 thick has its middle plane z = 5.5.
  for (double thickness : {0.9, 1.1}) {
    std::vector<Eigen::Vector3d> slab;
    for (double x : {-6.0, 6.0})
      for (double y : {-6.0, 6.0})
        for (double zz : {5.5 - thickness / 2, 5.5 + thickness / 2})
          slab.emplace_back(x, y, zz);
    const core::ConvexPolyhedron hull = core::ConvexPolyhedron::hullOf(slab);
    expectAgreement(hull, 0.5, g);
    const int64_t count = core::InsideColumns::build(hull, 0.5, g).count();
    EXPECT_EQ(count, thickness < 1.0 ? 0 : 12 * 12); // centres -5.5 .. 5.5 in x and y
  }
}

namespace {

double volumeOf(const core::ConvexPolyhedron& p) {
  double v = 0.0;
  for (const auto& t : p.triangles())
    v += p.vertices()[t[0]].dot(p.vertices()[t[1]].cross(p.vertices()[t[2]]));
  return v / 6.0;
}

std::vector<std::array<double, 3>> sortedVertices(const std::vector<Eigen::Vector3d>& vs) {
  std::vector<std::array<double, 3>> out;
  for (const Eigen::Vector3d& v : vs)
    out.push_back({v.x(), v.y(), v.z()});
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

} // namespace

TEST(IncrementalHull, MatchesQuickhullOnDegenerateAndGeneralPoints) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<Eigen::Vector3d> points;
    const bool lattice = trial % 2 == 0;
    std::uniform_int_distribution<int> cell(0, 9);
    std::uniform_real_distribution<double> u(-5.0, 5.0);
    // A flat start like the platform, then points in space, in batches.
    // Integer coordinates, as LatticeFrame gives: voxel centres 256 (2 ijk + 1), other points
    // rounded to the same unit.
    for (int i = 0; i < 6; ++i)
      points.emplace_back(std::round(1000 * u(rng)), std::round(1000 * u(rng)), 0.0);
    for (int i = 0; i < 20 + 15 * trial; ++i)
      points.push_back(
          lattice
              ? Eigen::Vector3d(512 * cell(rng) + 256, 512 * cell(rng) + 256, 512 * cell(rng) + 256)
              : Eigen::Vector3d(std::round(1000 * u(rng)), std::round(1000 * u(rng)),
                                std::round(1000 * u(rng)) + 5000));
    core::IncrementalHull incremental;
    for (size_t i = 0; i < points.size(); ++i) {
      incremental.insert(points[i]);
      if (i + 1 == 6) {
        EXPECT_EQ(incremental.dimension(), 2);
      }
    }
    const core::ConvexPolyhedron expected = core::ConvexPolyhedron::hullOf(points);
    const core::ConvexPolyhedron actual = incremental.polyhedron();
    ASSERT_EQ(actual.dimension(), 3);
    EXPECT_NEAR(volumeOf(actual), volumeOf(expected), 1e-12 * volumeOf(expected));
    // The same extreme points; points that a later point made coplanar with a face may stay
    // as vertices on the boundary, which changes neither the set nor its facet planes.
    const auto have = sortedVertices(actual.vertices());
    for (const auto& v : sortedVertices(expected.vertices()))
      EXPECT_TRUE(std::binary_search(have.begin(), have.end(), v));
    for (const Eigen::Vector3d& v : actual.vertices())
      EXPECT_NEAR(expected.signedDistance(v), 0.0, 1e-6);
    for (const Eigen::Vector3d& p : points)
      EXPECT_LE(incremental.signedDistance(p), 1e-6);
    // A closed surface: every directed edge has its reverse.
    std::map<std::pair<int32_t, int32_t>, int> edges;
    for (const auto& t : actual.triangles())
      for (int e = 0; e < 3; ++e)
        ++edges[{t[e], t[(e + 1) % 3]}];
    for (const auto& [edge, uses] : edges) {
      EXPECT_EQ(uses, 1);
      EXPECT_EQ(edges.count({edge.second, edge.first}), 1u);
    }
  }
}
